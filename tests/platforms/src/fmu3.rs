//! The FMI 3.0 FMU (`<dir>/fmi3/<id>.fmu`) loaded like [`crate::fmu`] loads an FMI 2.0 one:
//! its `modelDescription.xml` and this platform's binary (`binaries/<platform tuple>/`)
//! unpacked into a directory whose name is not ASCII, the library loaded, the fmi3 functions
//! this host calls resolved by name, Co-Simulation instances created with the native path
//! of the unpacked `resources/` directory and a logMessage callback.

use std::ffi::{c_char, c_void, CStr, CString};
use std::fs;
use std::io::Read;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use crate::fmu::{attr, Log, Status, Var};

/// The FMI 3.0 platform tuple of this platform and the binary's file extension.
pub const PLATFORM3: (&str, &str) = if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
    ("x86_64-windows", "dll")
} else if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
    ("x86_64-linux", "so")
} else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
    ("aarch64-linux", "so")
} else {
    ("unsupported", "")
};

pub type Instance = *mut c_void;
type Vrs = *const u32;
type LogMessage = unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char);

unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: Status,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if env.is_null() {
            return;
        }
        let text = |p: *const c_char| {
            if p.is_null() {
                "<NULL>".to_string()
            } else {
                // SAFETY: the FMU passes NUL-terminated strings.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        // SAFETY: env is the Log this host passed; it outlives the instance.
        let log = unsafe { &*(env as *const Log) };
        log.push((status, text(category), text(message)));
    }));
}

/// The fmi3 functions this host calls.
#[allow(non_snake_case)]
pub struct Fns {
    pub GetVersion: unsafe extern "C" fn() -> *const c_char,
    #[allow(clippy::type_complexity)]
    Instantiate: unsafe extern "C" fn(
        *const c_char,
        *const c_char,
        *const c_char,
        bool,
        bool,
        bool,
        bool,
        Vrs,
        usize,
        *mut c_void,
        Option<LogMessage>,
        *const c_void,
    ) -> Instance,
    pub FreeInstance: unsafe extern "C" fn(Instance),
    pub SetDebugLogging:
        unsafe extern "C" fn(Instance, bool, usize, *const *const c_char) -> Status,
    pub EnterInitializationMode:
        unsafe extern "C" fn(Instance, bool, f64, f64, bool, f64) -> Status,
    pub ExitInitializationMode: unsafe extern "C" fn(Instance) -> Status,
    pub SetFloat64: unsafe extern "C" fn(Instance, Vrs, usize, *const f64, usize) -> Status,
    pub SetInt64: unsafe extern "C" fn(Instance, Vrs, usize, *const i64, usize) -> Status,
    pub GetFloat64: unsafe extern "C" fn(Instance, Vrs, usize, *mut f64, usize) -> Status,
    pub GetInt32: unsafe extern "C" fn(Instance, Vrs, usize, *mut i32, usize) -> Status,
    pub GetInt64: unsafe extern "C" fn(Instance, Vrs, usize, *mut i64, usize) -> Status,
    pub GetBoolean: unsafe extern "C" fn(Instance, Vrs, usize, *mut bool, usize) -> Status,
    #[allow(clippy::type_complexity)]
    pub DoStep: unsafe extern "C" fn(
        Instance,
        f64,
        f64,
        bool,
        *mut bool,
        *mut bool,
        *mut bool,
        *mut f64,
    ) -> Status,
    pub GetFMUState: unsafe extern "C" fn(Instance, *mut *mut c_void) -> Status,
    pub SetFMUState: unsafe extern "C" fn(Instance, *mut c_void) -> Status,
    pub FreeFMUState: unsafe extern "C" fn(Instance, *mut *mut c_void) -> Status,
    pub SerializedFMUStateSize: unsafe extern "C" fn(Instance, *mut c_void, *mut usize) -> Status,
    pub SerializeFMUState: unsafe extern "C" fn(Instance, *mut c_void, *mut u8, usize) -> Status,
    pub DeserializeFMUState:
        unsafe extern "C" fn(Instance, *const u8, usize, *mut *mut c_void) -> Status,
}

pub struct Fmu3 {
    pub id: String,
    pub token: String,
    pub vars: Vec<Var>,
    pub f: Fns,
    resource_path: CString,
    // Dropped before the directory is removed.
    _lib: libloading::Library,
    dir: PathBuf,
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.dir);
    }
}

/// The variables of an FMI 3.0 modelDescription.xml of the types this host reads or sets
/// (`Float64`, `Int32`, `Int64`, `Enumeration`, `Boolean`).
fn variables(xml: &str) -> Result<Vec<Var>, String> {
    let start = xml.find("<ModelVariables>").ok_or("no ModelVariables")?;
    let end = xml
        .find("</ModelVariables>")
        .ok_or("no </ModelVariables>")?;
    let mut vars = Vec::new();
    for elem in xml[start..end].split('<').skip(2) {
        let Some(ty) = ["Float64", "Int32", "Int64", "Enumeration", "Boolean"]
            .into_iter()
            .find(|t| elem.starts_with(&format!("{t} ")))
        else {
            continue;
        };
        let head = &elem[..elem.find('>').ok_or("an unterminated variable")?];
        vars.push(Var {
            name: attr(head, "name").ok_or("a variable without a name")?,
            vr: attr(head, "valueReference")
                .and_then(|v| v.parse().ok())
                .ok_or("a variable without a valueReference")?,
            ty: ty.to_string(),
            causality: attr(head, "causality").unwrap_or_else(|| "local".into()),
        });
    }
    Ok(vars)
}

/// The entry `name` of the archive `path`.
fn unzip(path: &Path, name: &str) -> Result<Vec<u8>, String> {
    let file = fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut entry = zip
        .by_name(name)
        .map_err(|e| format!("{}: {name}: {e}", path.display()))?;
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).map_err(|e| e.to_string())?;
    Ok(bytes)
}

impl Fmu3 {
    /// Unpacks `<fmu_dir>/fmi3/<id>.fmu` and loads this platform's binary.
    pub fn load(fmu_dir: &Path, id: &str) -> Result<Self, String> {
        let path = fmu_dir.join("fmi3").join(format!("{id}.fmu"));
        let xml =
            String::from_utf8(unzip(&path, "modelDescription.xml")?).map_err(|e| e.to_string())?;
        let (folder, ext) = PLATFORM3;
        let binary = unzip(&path, &format!("binaries/{folder}/{id}.{ext}"))?;
        let dir = std::env::temp_dir().join(format!(
            "fw-platform-h\u{f4}te-\u{3bc}-{}-fmi3-{id}",
            std::process::id()
        ));
        let bin_dir = dir.join("binaries").join(folder);
        fs::create_dir_all(&bin_dir).map_err(|e| format!("{}: {e}", bin_dir.display()))?;
        fs::create_dir_all(dir.join("resources")).map_err(|e| e.to_string())?;
        let lib_path = bin_dir.join(format!("{id}.{ext}"));
        fs::write(&lib_path, binary).map_err(|e| e.to_string())?;
        fs::write(dir.join("modelDescription.xml"), &xml).map_err(|e| e.to_string())?;
        let token = attr(&xml, "instantiationToken").ok_or("no instantiationToken")?;
        let model_identifier = xml
            .split("<CoSimulation")
            .nth(1)
            .and_then(|c| attr(c, "modelIdentifier"));
        if model_identifier.as_deref() != Some(id) {
            return Err(format!(
                "CoSimulation modelIdentifier {model_identifier:?}, not {id}"
            ));
        }
        let resources = std::path::absolute(dir.join("resources")).map_err(|e| e.to_string())?;
        let resource_path = format!("{}{}", resources.display(), std::path::MAIN_SEPARATOR);
        let resource_path = CString::new(resource_path).map_err(|e| e.to_string())?;
        // SAFETY: loading the FMU's library runs its initializers, as an importer does.
        let lib = unsafe { libloading::Library::new(&lib_path) }
            .map_err(|e| format!("cannot load {}: {e}", lib_path.display()))?;
        macro_rules! sym {
            ($name:literal) => {
                // SAFETY: the symbol is the FMI 3.0 function of that name, whose C signature
                // the field declares (fmi3FunctionTypes.h).
                *unsafe { lib.get(concat!("fmi3", $name).as_bytes()) }
                    .map_err(|e| format!("{id}: fmi3{}: {e}", $name))?
            };
        }
        let f = Fns {
            GetVersion: sym!("GetVersion"),
            Instantiate: sym!("InstantiateCoSimulation"),
            FreeInstance: sym!("FreeInstance"),
            SetDebugLogging: sym!("SetDebugLogging"),
            EnterInitializationMode: sym!("EnterInitializationMode"),
            ExitInitializationMode: sym!("ExitInitializationMode"),
            SetFloat64: sym!("SetFloat64"),
            SetInt64: sym!("SetInt64"),
            GetFloat64: sym!("GetFloat64"),
            GetInt32: sym!("GetInt32"),
            GetInt64: sym!("GetInt64"),
            GetBoolean: sym!("GetBoolean"),
            DoStep: sym!("DoStep"),
            GetFMUState: sym!("GetFMUState"),
            SetFMUState: sym!("SetFMUState"),
            FreeFMUState: sym!("FreeFMUState"),
            SerializedFMUStateSize: sym!("SerializedFMUStateSize"),
            SerializeFMUState: sym!("SerializeFMUState"),
            DeserializeFMUState: sym!("DeserializeFMUState"),
        };
        Ok(Self {
            id: id.to_string(),
            token,
            vars: variables(&xml)?,
            f,
            resource_path,
            _lib: lib,
            dir,
        })
    }

    pub fn resource_path(&self) -> &str {
        self.resource_path.to_str().unwrap_or_default()
    }

    /// The value reference of variable `name`.
    pub fn vr(&self, name: &str) -> Result<u32, String> {
        self.vars
            .iter()
            .find(|v| v.name == name)
            .map(|v| v.vr)
            .ok_or_else(|| format!("{}: no variable {name}", self.id))
    }

    /// A Co-Simulation instance (no event mode, no early return) logging into `log`.
    pub fn instantiate(&self, name: &str, log: &Log) -> Result<Instance, String> {
        let name_c = CString::new(name).map_err(|e| e.to_string())?;
        let token = CString::new(self.token.as_str()).map_err(|e| e.to_string())?;
        // SAFETY: valid strings; the FMU copies them; log outlives the instance.
        let c = unsafe {
            (self.f.Instantiate)(
                name_c.as_ptr(),
                token.as_ptr(),
                self.resource_path.as_ptr(),
                false,
                true,
                false,
                false,
                std::ptr::null(),
                0,
                log as *const Log as *mut c_void,
                Some(log_message),
                std::ptr::null(),
            )
        };
        if c.is_null() {
            return Err(format!(
                "{}: fmi3InstantiateCoSimulation returned NULL",
                self.id
            ));
        }
        Ok(c)
    }
}
