//! Builds the FMU cdylibs and packs `target/fmu/<id>.fmu` for FrictionWedge (the product),
//! CarBody and TrackIrregularity (its vehicle-level companions): `modelDescription.xml`
//! (generated from each Rust variable table, also written to `modelDescription/`; the
//! variable tables of README.md are regenerated too),
//! `binaries/linux64/<id>.so`, `documentation/index.html`, and `binaries/win64/<id>.dll` when
//! the Windows target is installed.
//!
//! `cargo run --release -p fmu-build [-- --skip-windows] [--only <id>]`

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use fmi2_slave::{docs, model_description};
use fmi_core::variables::ModelInfo;

/// One FMU to build.
struct Fmu {
    info: &'static ModelInfo,
    /// The cdylib crate exporting it.
    crate_name: &'static str,
    /// Where its modelDescription.xml is kept in the repository.
    committed_xml: &'static str,
    /// HTML between the title and the variable table.
    intro: &'static str,
}

const FMUS: [Fmu; 3] = [
    Fmu {
        info: &friction_wedge::fmu::INFO,
        crate_name: "friction_wedge_fmu",
        committed_xml: "modelDescription.xml",
        intro: FRICTION_WEDGE_INTRO,
    },
    Fmu {
        info: &vehicle::car_body_fmu::INFO,
        crate_name: "car_body_fmu",
        committed_xml: "CarBody.xml",
        intro: CAR_BODY_INTRO,
    },
    Fmu {
        info: &vehicle::track_fmu::INFO,
        crate_name: "track_fmu",
        committed_xml: "TrackIrregularity.xml",
        intro: TRACK_INTRO,
    },
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"))
}

fn cargo_build(crate_name: &str, target: Option<&str>) -> Result<PathBuf, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root())
        .args(["build", "--release", "--lib", "-p", crate_name]);
    if let Some(t) = target {
        cmd.args(["--target", t]);
        if t == "x86_64-pc-windows-gnu" {
            // bindgen (fmi-sys) needs the MinGW compiler's own headers (mm_malloc.h).
            if let Some(dir) = mingw_include_dir() {
                cmd.env(
                    "BINDGEN_EXTRA_CLANG_ARGS_x86_64_pc_windows_gnu",
                    format!("-I{}", dir.display()),
                );
            }
        }
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo build failed for {}",
            target.unwrap_or("the host")
        ));
    }
    let dir = match target {
        Some(t) => target_dir().join(t).join("release"),
        None => target_dir().join("release"),
    };
    Ok(match target {
        Some(t) if t.contains("windows") => dir.join(format!("{crate_name}.dll")),
        _ => dir.join(format!("lib{crate_name}.so")),
    })
}

/// The MinGW GCC include directory holding mm_malloc.h (win32 threading flavour first).
fn mingw_include_dir() -> Option<PathBuf> {
    let mut dirs: Vec<PathBuf> = fs::read_dir("/usr/lib/gcc/x86_64-w64-mingw32")
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path().join("include")))
        .filter(|p| p.join("mm_malloc.h").exists())
        .collect();
    dirs.sort_by_key(|p| !p.to_string_lossy().contains("win32"));
    dirs.into_iter().next()
}

fn windows_target_installed() -> bool {
    Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .any(|l| l.trim() == "x86_64-pc-windows-gnu")
        })
        .unwrap_or(false)
        && Command::new("x86_64-w64-mingw32-gcc")
            .arg("--version")
            .output()
            .is_ok()
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn documentation(f: &Fmu) -> String {
    let info = f.info;
    let mut rows = String::new();
    for v in info.variables {
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            v.name,
            v.value_reference,
            model_description::type_element(v.kind.base()),
            v.causality.attribute(),
            v.unit.unwrap_or(""),
            v.kind.start_text(),
            html_escape(v.description)
        ));
    }
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{id} FMU</title>
<style>body{{font-family:sans-serif;max-width:72em;margin:2em auto}}td,th{{border:1px solid #ccc;padding:2px 6px}}table{{border-collapse:collapse}}</style>
</head><body>
<h1>{id} — {description}</h1>
<p>FMI 2.0 Co-Simulation slave, version {version}.</p>
{intro}<h2>Variables</h2>
<table><tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>unit</th><th>start</th><th>description</th></tr>
{rows}</table>
</body></html>
"#,
        id = info.model_identifier,
        description = html_escape(info.description),
        version = info.version,
        intro = f.intro,
    )
}

const FRICTION_WEDGE_INTRO: &str = r#"<p>The vertical stick-slip dynamics of a bolster, two friction
wedges and a side frame with Coulomb friction on both wedge faces (Lyu et al., Shock and Vibration 2021,
eqs 1–13, Table 1 defaults), derived from first principles. Between events the motion in each mode is
integrated in closed form; the times where the bolster velocity reaches zero and where a stick ends are
located to 1e-14 s by a certified search, inside <code>fmi2DoStep</code>, for any communication step.</p>
<h2>Model</h2>
<ul>
<li>Relative coordinates: <code>bolster_displacement</code> Y<sub>b</sub> is measured from the side frame.</li>
<li>Three modes: slide up, slide down, stick. At zero velocity the paper's sticking band decides
(<code>stick_rule</code> = 0), or full two-face Coulomb admissibility (<code>stick_rule</code> = 1).</li>
<li>Excitation: internal A cos(2πft) of the side frame (<code>excitation_source</code> = 0), or the
side-frame inputs (<code>excitation_source</code> = 1; the acceleration input drives the motion and is
integrated exactly as a polynomial over the step from the derivatives set by
<code>fmi2SetRealInputDerivatives</code>, orders 1–3).</li>
<li><code>bolster_external_force</code> acts on the whole bolster, + up.</li>
<li>A negative normal force means the bilateral contact model is invalid: by default the FMU goes on,
sets <code>contact_lost</code> and warns once per episode; with <code>contact_loss_action</code> = 1 it
returns fmi2Discard with fmi2LastSuccessfulTime at the exact time of the loss.</li>
<li>While stuck, the contact forces are statically indeterminate; the FMU reports the midpoint of the
segment of admissible force states.</li>
<li>FMU state: get/set and serialize (portable, versioned, CRC-checked byte format).</li>
</ul>
<h2>Use from fmpy</h2>
<pre>from fmpy import simulate_fmu
r = simulate_fmu("FrictionWedge.fmu", stop_time=2.0, output_interval=1e-3,
                 start_values={"excitation_frequency": 5.0, "excitation_amplitude": 0.015},
                 output=["bolster_displacement", "sticking", "force_on_side_frame"])
print(r["bolster_displacement"][-1], r["sticking"].mean())</pre>
"#;

const CAR_BODY_INTRO: &str = r#"<p>A rigid car body in bounce z and pitch θ (front end up) on two center-plate
spring-dampers at x = ±l. Inputs: the absolute displacement and velocity of the front and rear bolster
centers (for friction-wedge FMUs: <code>excitation_displacement + bolster_displacement</code>, averaged over
the two side frames of a bogie). Outputs: the center-plate forces (+ up on the car body; apply half of
the negated force to each side's <code>bolster_external_force</code>), the motion, and the energies
(<code>kinetic_energy + potential_energy = center_plate_work − damping_energy</code>, exact per step).
Each step is integrated exactly: the polynomial inputs (values and fmi2SetRealInputDerivatives orders 1–3)
are appended to the state and one matrix exponential advances the whole linear system; Van Loan's
block exponential gives the work integrals. See docs/vehicle.md of the project.</p>
"#;

const TRACK_INTRO: &str = r#"<p>A source without inputs: the vertical displacement, velocity and acceleration of
the four side frames of a wagon running at <code>speed</code> over a vertical rail irregularity drawn from
the FRA track-class PSD S(Ω) = k A<sub>v</sub> Ω<sub>c</sub>²/(Ω²(Ω² + Ω<sub>c</sub>²)) (one-sided, Ω in
rad/m) as a sum of cosines with seeded random phases. Each side frame follows the mean height of its rail
under its two axles; the rear bogie sees the front bogie's track 2l/V later. Left and right rails are
independent. A C³ fade-in starts everything at rest. fmi2GetRealOutputDerivatives serves exact time
derivatives up to order 3, to feed the friction-wedge FMU's input derivatives. See docs/vehicle.md.</p>
"#;

fn add(zip: &mut zip::ZipWriter<fs::File>, name: &str, bytes: &[u8]) -> Result<(), String> {
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    zip.start_file(name, opts).map_err(|e| e.to_string())?;
    zip.write_all(bytes).map_err(|e| e.to_string())
}

fn build(f: &Fmu, skip_windows: bool) -> Result<PathBuf, String> {
    let id = f.info.model_identifier;
    let xml = model_description::xml(f.info);
    let md_dir = root().join("modelDescription");
    fs::create_dir_all(&md_dir).map_err(|e| e.to_string())?;
    let md_path = md_dir.join(f.committed_xml);
    if fs::read_to_string(&md_path).ok().as_deref() != Some(xml.as_str()) {
        fs::write(&md_path, &xml).map_err(|e| e.to_string())?;
        eprintln!("fmu-build: regenerated {}", md_path.display());
    }
    let so = cargo_build(f.crate_name, None)?;
    let so_bytes = fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
    let dll = if !skip_windows && windows_target_installed() {
        match cargo_build(f.crate_name, Some("x86_64-pc-windows-gnu"))
            .and_then(|p| fs::read(&p).map_err(|e| e.to_string()))
        {
            Ok(b) => Some(b),
            Err(e) => {
                eprintln!("fmu-build: Windows binary of {id} skipped: {e}");
                None
            }
        }
    } else {
        None
    };
    let out_dir = target_dir().join("fmu");
    fs::create_dir_all(&out_dir).map_err(|e| e.to_string())?;
    let fmu = out_dir.join(format!("{id}.fmu"));
    let tmp = out_dir.join(format!("{id}.fmu.{}.partial", std::process::id()));
    let file = fs::File::create(&tmp).map_err(|e| e.to_string())?;
    let mut zip = zip::ZipWriter::new(file);
    add(&mut zip, "modelDescription.xml", xml.as_bytes())?;
    add(&mut zip, &format!("binaries/linux64/{id}.so"), &so_bytes)?;
    if let Some(d) = &dll {
        add(&mut zip, &format!("binaries/win64/{id}.dll"), d)?;
    }
    add(
        &mut zip,
        "documentation/index.html",
        documentation(f).as_bytes(),
    )?;
    zip.finish().map_err(|e| e.to_string())?;
    fs::rename(&tmp, &fmu).map_err(|e| e.to_string())?;
    eprintln!(
        "fmu-build: wrote {} (linux64{})",
        fmu.display(),
        if dll.is_some() { ", win64" } else { "" }
    );
    Ok(fmu)
}

/// Regenerates the variable table of each FMU in README.md (between its markers).
fn update_readme() -> Result<(), String> {
    let path = root().join("README.md");
    let readme = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut text = readme.clone();
    for f in &FMUS {
        let id = format!("variables:{}", f.info.model_identifier);
        text = docs::splice(&text, &id, &docs::variable_table(f.info))
            .map_err(|e| format!("README.md: {e}"))?;
    }
    if text != readme {
        fs::write(&path, text).map_err(|e| e.to_string())?;
        eprintln!("fmu-build: regenerated the variable tables of README.md");
    }
    Ok(())
}

fn run() -> Result<Vec<PathBuf>, String> {
    let (mut skip_windows, mut only) = (false, None);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--skip-windows" => skip_windows = true,
            "--only" => only = Some(args.next().ok_or("--only needs an FMU name")?),
            _ => {
                return Err(format!(
                    "unknown argument {a}: use [--skip-windows] [--only <id>]"
                ))
            }
        }
    }
    let chosen: Vec<&Fmu> = FMUS
        .iter()
        .filter(|f| only.as_deref().is_none_or(|o| o == f.info.model_identifier))
        .collect();
    if chosen.is_empty() {
        return Err(format!(
            "no FMU named {}: known are {}",
            only.unwrap_or_default(),
            FMUS.iter()
                .map(|f| f.info.model_identifier)
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    update_readme()?;
    chosen.iter().map(|f| build(f, skip_windows)).collect()
}

fn main() -> ExitCode {
    match run() {
        Ok(paths) => {
            for p in paths {
                println!("{}", p.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("fmu-build: error: {e}");
            ExitCode::FAILURE
        }
    }
}
