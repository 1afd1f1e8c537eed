//! The link directives of an FMU cdylib (`-z nodelete` on Linux; rustc's own export list is
//! exactly the `#[no_mangle]` fmi3 functions of `export_fmi3!`), shared with the FMI 2.0 one.

fn main() {
    fmi2_link::export_only_fmi2();
}
