//! Build-script helper for FMI 2.0 Co-Simulation cdylibs: hides every dynamic symbol but the
//! 34 functions of the FMI 2.0 API (fmi-sys exports a stray `callback_log`). A linker version
//! script on Linux; `--exclude-symbols` with MinGW (where rustc's own export list still wins).
//! On Linux the library is also marked `-z nodelete`: `dlclose` never unmaps it, so instances
//! outlive a host's unload and reload of the library.
//!
//! Call [`export_only_fmi2`] from the `build.rs` of the crate that builds the cdylib:
//! `cargo:rustc-cdylib-link-arg` applies only to the package whose build script prints it.

/// The FMI 2.0 Co-Simulation functions a slave exports.
pub const FMI2_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The linker version script that exports [`FMI2_FUNCTIONS`] and nothing else.
pub fn version_script() -> String {
    format!(
        "{{\n  global:\n{}  local:\n    callback_log;\n    *;\n}};\n",
        FMI2_FUNCTIONS
            .iter()
            .map(|n| format!("    {n};\n"))
            .collect::<String>()
    )
}

/// Prints the cargo directives that restrict the cdylib's exports to the FMI 2.0 API.
pub fn export_only_fmi2() {
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").unwrap_or_default());
    let script = out.join("fmi2.version");
    if std::fs::write(&script, version_script()).is_ok() {
        let target_os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
        if target_os == "linux" {
            println!(
                "cargo:rustc-cdylib-link-arg=-Wl,--version-script={}",
                script.display()
            );
            // Never unmapped: a host that dlcloses and reloads the library while instances
            // are alive (ecos) finds the same statics (the live-instance registry).
            println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
        }
        let target_env = std::env::var("CARGO_CFG_TARGET_ENV").unwrap_or_default();
        if target_os == "windows" && target_env == "gnu" {
            println!("cargo:rustc-cdylib-link-arg=-Wl,--exclude-symbols,callback_log");
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}

#[cfg(test)]
mod tests {
    #[test]
    fn script_lists_every_function_once() {
        let s = super::version_script();
        for f in super::FMI2_FUNCTIONS {
            assert_eq!(s.matches(&format!(" {f};")).count(), 1, "{f}");
        }
    }
}
