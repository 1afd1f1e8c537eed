//! Documentation generated from a [`ModelInfo`]: the Markdown variable table that the
//! project's README carries between marker comments, and the splice that puts it there.

use std::fmt::Write;

use fmi_core::variables::ModelInfo;

use crate::model_description::type_element;

/// The Markdown table of the variables: name, value reference, type, causality, unit, start
/// value, description.
pub fn variable_table(m: &ModelInfo) -> String {
    let mut t = String::from(
        "| name | vr | type | causality | unit | start | description |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for v in m.variables {
        let _ = writeln!(
            t,
            "| `{}` | {} | {} | {} | {} | {} | {} |",
            v.name,
            v.value_reference,
            type_element(v.kind.base()),
            v.causality.attribute(),
            v.unit.unwrap_or(""),
            v.kind.start_text(),
            v.description.replace('|', "\\|")
        );
    }
    t
}

/// The marker comments around the generated block `id` of a document.
pub fn markers(id: &str) -> (String, String) {
    (
        format!("<!-- {id} begin (generated: do not edit) -->\n"),
        format!("<!-- {id} end -->\n"),
    )
}

/// `document` with the block between the markers of `id` replaced by `content`; an error if
/// the markers are missing or out of order.
pub fn splice(document: &str, id: &str, content: &str) -> Result<String, String> {
    let (begin, end) = markers(id);
    let start = document
        .find(&begin)
        .ok_or_else(|| format!("no marker {}", begin.trim_end()))?
        + begin.len();
    let stop = document[start..]
        .find(&end)
        .ok_or_else(|| format!("no marker {} after its begin", end.trim_end()))?
        + start;
    Ok(format!(
        "{}{content}{}",
        &document[..start],
        &document[stop..]
    ))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn splice_replaces_only_the_block_and_needs_both_markers() {
        let (b, e) = markers("x");
        let doc = format!("head\n{b}old\n{e}tail\n");
        assert_eq!(
            splice(&doc, "x", "new\n").unwrap(),
            format!("head\n{b}new\n{e}tail\n")
        );
        assert!(splice("head\n", "x", "new\n").is_err());
        assert!(splice(&format!("{e}{b}"), "x", "new\n").is_err());
    }
}
