//! Builds the FMU cdylibs and packs `target/fmu/<id>.fmu` for FrictionWedge (the product),
//! CarBody and TrackIrregularity (its vehicle-level companions): `modelDescription.xml`
//! (generated from each Rust variable table, also written to `modelDescription/`; the
//! variable tables of README.md are regenerated too),
//! `documentation/index.html` and the binaries `binaries/linux64/<id>.so` (the host),
//! `binaries/win64/<id>.dll` (x86_64-pc-windows-gnu, MinGW-w64) and
//! `binaries/aarch64-linux/<id>.so` (aarch64-unknown-linux-gnu). Each platform is built once for
//! all the FMUs (one cargo invocation); a cross platform whose Rust target or linker is missing
//! is left out with a line saying why.
//!
//! FrictionWedge is packed a second time as an FMI 3.0 FMU, `target/fmu/fmi3/FrictionWedge.fmu`
//! (crate `friction_wedge_fmu3`, modelDescription.xml also written to
//! `modelDescription/fmi3/FrictionWedge.xml`), with the binaries under the FMI 3.0 platform
//! tuples `x86_64-linux`, `x86_64-windows` and `aarch64-linux`, built in the same cargo
//! invocations.
//!
//! `cargo run --release -p fmu-build [-- --host-only] [--skip-windows] [--skip-aarch64] [--only <id>]`

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use fmi2_slave::{docs, model_description};
use fmi_core::variables::{ModelInfo, Variable};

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

/// The FMI 3.0 FMUs: the model, its cdylib crate (exporting `fmi3_slave::export_fmi3!`) and
/// where its modelDescription.xml is kept; packed into `target/fmu/fmi3/`.
const FMUS3: [Fmu; 1] = [Fmu {
    info: &friction_wedge::fmu::INFO,
    crate_name: "friction_wedge_fmu3",
    committed_xml: "fmi3/FrictionWedge.xml",
    intro: FRICTION_WEDGE3_INTRO,
}];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"))
}

/// One platform of the packed binaries.
struct Platform {
    /// The folder under `binaries/` (FMI 2.0 names; FMI 3.0 platform tuples since 2.0.4 for
    /// the platforms FMI 2.0 does not name).
    folder: &'static str,
    /// The folder under `binaries/` of an FMI 3.0 FMU (its platform tuple).
    folder3: &'static str,
    /// The Rust target; `None` for the host (linux64).
    triple: Option<&'static str>,
    /// The C compiler that links it (the rustc linker of the target) and its Debian package.
    linker: &'static str,
    package: &'static str,
}

const HOST: Platform = Platform {
    folder: "linux64",
    folder3: "x86_64-linux",
    triple: None,
    linker: "cc",
    package: "gcc",
};

const CROSS: [Platform; 2] = [
    Platform {
        folder: "win64",
        folder3: "x86_64-windows",
        triple: Some("x86_64-pc-windows-gnu"),
        linker: "x86_64-w64-mingw32-gcc",
        package: "gcc-mingw-w64-x86-64",
    },
    Platform {
        folder: "aarch64-linux",
        folder3: "aarch64-linux",
        triple: Some("aarch64-unknown-linux-gnu"),
        linker: "aarch64-linux-gnu-gcc",
        package: "gcc-aarch64-linux-gnu",
    },
];

impl Platform {
    /// The file name of `crate_name`'s cdylib and of the packed binary of model `id`.
    fn file_names(&self, crate_name: &str, id: &str) -> (String, String) {
        if self.folder == "win64" {
            (format!("{crate_name}.dll"), format!("{id}.dll"))
        } else {
            (format!("lib{crate_name}.so"), format!("{id}.so"))
        }
    }

    fn release_dir(&self) -> PathBuf {
        match self.triple {
            Some(t) => target_dir().join(t).join("release"),
            None => target_dir().join("release"),
        }
    }

    /// Why this platform cannot be built here, if it cannot.
    fn missing(&self) -> Option<String> {
        let triple = self.triple?;
        let sysroot = Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
            .args(["--print", "sysroot"])
            .output()
            .ok()
            .and_then(|o| String::from_utf8(o.stdout).ok())
            .map(|s| PathBuf::from(s.trim()));
        let std_installed = sysroot
            .map(|s| s.join("lib/rustlib").join(triple).join("lib").is_dir())
            .unwrap_or(false);
        if !std_installed {
            return Some(format!(
                "the Rust target {triple} is not installed (rustup target add {triple})"
            ));
        }
        let linker_runs = Command::new(self.linker)
            .arg("--version")
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        if !linker_runs {
            return Some(format!(
                "its linker {} is missing (apt-get install {})",
                self.linker, self.package
            ));
        }
        None
    }

    /// Builds the cdylibs of `fmus` for this platform in one cargo invocation.
    fn build(&self, crates: &[&str]) -> Result<(), String> {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(root())
            .args(["build", "--release", "--lib"]);
        for c in crates {
            cmd.args(["-p", c]);
        }
        if let Some(t) = self.triple {
            cmd.args(["--target", t]);
            // The linker of the target (also in .cargo/config.toml, for plain cargo commands).
            let var = format!("CARGO_TARGET_{}_LINKER", t.to_uppercase().replace('-', "_"));
            if std::env::var_os(&var).is_none() {
                cmd.env(var, self.linker);
            }
        }
        let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
        if status.success() {
            Ok(())
        } else {
            Err(format!(
                "cargo build failed for {} ({}); `scripts/build-fmu --host-only` builds linux64 alone",
                self.folder,
                self.triple.unwrap_or("host")
            ))
        }
    }
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The documentation of an FMU: `kind` names the standard and interface, `type_name` gives
/// each variable's type as that standard names it.
fn documentation(f: &Fmu, kind: &str, type_name: fn(&Variable) -> &'static str) -> String {
    let info = f.info;
    let mut rows = String::new();
    for v in info.variables {
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            v.name,
            v.value_reference,
            type_name(v),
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
<p>{kind}, version {version}.</p>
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

const FRICTION_WEDGE3_INTRO: &str = r#"<p>The FrictionWedge model of the FMI 2.0 FMU (the same
variables, start values and results), as an FMI 3.0 FMU for Co-Simulation and Model Exchange:
<code>fmi3DoStep</code> handles every stick/slip event inside the step, exactly as <code>fmi2DoStep</code>
does, with the same results to the bit; Model Exchange has the states, event indicators (the variables
<code>event_indicator_0</code>…<code>event_indicator_9</code>) and event iteration of the FMI 2.0 FMU. The integer choices are Enumerations (<code>fmi3GetInt64</code>/<code>fmi3SetInt64</code>);
the independent variable <code>time</code> has value reference 0. There are no input derivatives in FMI 3.0:
with <code>excitation_source</code> = 1 the inputs hold their values over a step. Co-Simulation's event
mode, early return and intermediate update are not provided yet.</p>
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

/// The FMI 2.0 type name of a variable.
fn type2(v: &Variable) -> &'static str {
    model_description::type_element(v.kind.base())
}

/// The FMI 3.0 type name of a variable.
fn type3(v: &Variable) -> &'static str {
    fmi3_slave::model_description::type_name(fmi3_slave::model_description::Fmi3Type::of(v))
}

/// How an FMU is packed: FMI 2.0 or FMI 3.0.
#[derive(Clone, Copy, PartialEq)]
enum Standard {
    Fmi2,
    Fmi3,
}

/// Packs `target/fmu/<id>.fmu` (FMI 2.0) or `target/fmu/fmi3/<id>.fmu` (FMI 3.0) with the
/// binaries of `platforms` (already built).
fn pack(f: &Fmu, platforms: &[&Platform], standard: Standard) -> Result<PathBuf, String> {
    let id = f.info.model_identifier;
    let (xml, kind, type_name, sub) = match standard {
        Standard::Fmi2 => (
            model_description::xml(f.info),
            "FMI 2.0 Co-Simulation slave",
            type2 as fn(&Variable) -> &'static str,
            "",
        ),
        Standard::Fmi3 => (
            fmi3_slave::model_description::xml(f.info),
            "FMI 3.0 FMU for Co-Simulation and Model Exchange (no Co-Simulation event mode or early return yet; see docs/fmi3.md of the project)",
            type3 as fn(&Variable) -> &'static str,
            "fmi3",
        ),
    };
    let md_dir = root().join("modelDescription");
    fs::create_dir_all(&md_dir).map_err(|e| e.to_string())?;
    let md_path = md_dir.join(f.committed_xml);
    if let Some(parent) = md_path.parent() {
        fs::create_dir_all(parent).map_err(|e| e.to_string())?;
    }
    if fs::read_to_string(&md_path).ok().as_deref() != Some(xml.as_str()) {
        fs::write(&md_path, &xml).map_err(|e| e.to_string())?;
        eprintln!("fmu-build: regenerated {}", md_path.display());
    }
    let out_dir = target_dir().join("fmu").join(sub);
    fs::create_dir_all(&out_dir).map_err(|e| e.to_string())?;
    let fmu = out_dir.join(format!("{id}.fmu"));
    let tmp = out_dir.join(format!("{id}.fmu.{}.partial", std::process::id()));
    let file = fs::File::create(&tmp).map_err(|e| e.to_string())?;
    let mut zip = zip::ZipWriter::new(file);
    // One modelDescription.xml (one GUID) for every platform's binary.
    add(&mut zip, "modelDescription.xml", xml.as_bytes())?;
    for p in platforms {
        let (built, packed) = p.file_names(f.crate_name, id);
        let path = p.release_dir().join(built);
        let bytes = fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let folder = match standard {
            Standard::Fmi2 => p.folder,
            Standard::Fmi3 => p.folder3,
        };
        add(&mut zip, &format!("binaries/{folder}/{packed}"), &bytes)?;
    }
    add(
        &mut zip,
        "documentation/index.html",
        documentation(f, kind, type_name).as_bytes(),
    )?;
    zip.finish().map_err(|e| e.to_string())?;
    fs::rename(&tmp, &fmu).map_err(|e| e.to_string())?;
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

const USAGE: &str = "[--host-only] [--skip-windows] [--skip-aarch64] [--only <id>]";

fn run() -> Result<Vec<PathBuf>, String> {
    if !cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        return Err(
            "fmu-build runs on x86-64 Linux: the host's binaries are the linux64 ones".into(),
        );
    }
    let (mut skip, mut only) = (Vec::new(), None);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--host-only" => skip.extend(CROSS.iter().map(|p| (p.folder, "--host-only"))),
            "--skip-windows" => skip.push(("win64", "--skip-windows")),
            "--skip-aarch64" => skip.push(("aarch64-linux", "--skip-aarch64")),
            "--only" => only = Some(args.next().ok_or("--only needs an FMU name")?),
            _ => return Err(format!("unknown argument {a}: use {USAGE}")),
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
    let mut platforms = vec![&HOST];
    for p in &CROSS {
        if let Some((_, flag)) = skip.iter().find(|(folder, _)| *folder == p.folder) {
            eprintln!("fmu-build: {} left out ({flag})", p.folder);
        } else if let Some(why) = p.missing() {
            eprintln!(
                "fmu-build: {} left out: {why}; scripts/setup installs it",
                p.folder
            );
        } else {
            platforms.push(p);
        }
    }
    let chosen3: Vec<&Fmu> = FMUS3
        .iter()
        .filter(|f| only.as_deref().is_none_or(|o| o == f.info.model_identifier))
        .collect();
    let crates: Vec<&str> = chosen
        .iter()
        .chain(&chosen3)
        .map(|f| f.crate_name)
        .collect();
    for p in &platforms {
        p.build(&crates)?;
    }
    let mut packed = chosen
        .iter()
        .map(|f| pack(f, &platforms, Standard::Fmi2))
        .collect::<Result<Vec<_>, _>>()?;
    for f in &chosen3 {
        packed.push(pack(f, &platforms, Standard::Fmi3)?);
    }
    let names = |fmus: &[&Fmu]| {
        fmus.iter()
            .map(|f| f.info.model_identifier)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let fmi3 = if chosen3.is_empty() {
        String::new()
    } else {
        format!(" and FMI 3.0 {}", names(&chosen3))
    };
    eprintln!(
        "fmu-build: packed FMI 2.0 {}{fmi3} for {}",
        names(&chosen),
        platforms
            .iter()
            .map(|p| p.folder)
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(packed)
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
