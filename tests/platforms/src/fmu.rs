//! One packed FMU loaded the way an importer on this platform loads it: the archive's
//! `modelDescription.xml` and this platform's binary unpacked into a directory whose name is
//! not ASCII, the library loaded (dlopen / LoadLibraryW), the fmi2 functions resolved by
//! name, instances created with a `file:///` resource URI of that directory (UTF-8,
//! percent-encoded) and this host's logger.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::fs;
use std::io::Read;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The FMI 2.0 folder of this platform's binaries and the binary's file extension.
pub const PLATFORM: (&str, &str) = if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
    ("win64", "dll")
} else if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
    ("linux64", "so")
} else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
    ("aarch64-linux", "so")
} else {
    ("unsupported", "")
};

pub type Component = *mut c_void;
pub type Status = c_int;
pub const OK: Status = 0;

/// The logger as this host declares it: FMI 2.0's logger is C-variadic
/// (`env, instanceName, status, category, message, ...`), which stable Rust cannot define.
/// The FMUs always call it as `logger(env, name, status, category, "%s", text)`; on all three
/// platforms (x86-64 System V, Windows x64, AAPCS64 on Linux) a variadic argument is passed
/// where the same non-variadic parameter would be, so the sixth parameter is `text`. It is
/// read only when the format is exactly "%s"; any other format is recorded as a violation.
type Logger = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    Status,
    *const c_char,
    *const c_char,
    *const c_char,
);

#[repr(C)]
struct Callbacks {
    logger: Option<Logger>,
    allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    env: *mut c_void,
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

unsafe extern "C" fn host_calloc(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc accepts any sizes (NULL on overflow).
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn host_free(p: *mut c_void) {
    // SAFETY: p came from host_calloc or is NULL.
    unsafe { free(p) }
}

/// One logged message: status, category, text.
pub type Message = (Status, String, String);

/// The messages of one instance (its componentEnvironment points here).
#[derive(Default)]
pub struct Log(Mutex<Vec<Message>>);

impl Log {
    pub fn push(&self, m: Message) {
        if let Ok(mut g) = self.0.lock() {
            g.push(m);
        }
    }

    pub fn take(&self) -> Vec<Message> {
        match self.0.lock() {
            Ok(mut g) => std::mem::take(&mut *g),
            Err(p) => std::mem::take(&mut *p.into_inner()),
        }
    }
}

unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

unsafe extern "C" fn host_logger(
    env: *mut c_void,
    _instance: *const c_char,
    status: Status,
    category: *const c_char,
    message: *const c_char,
    arg: *const c_char,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: env is the Log this host passed; it outlives the instance.
        let log = unsafe { &*(env as *const Log) };
        // SAFETY: NUL-terminated strings; `arg` is read only after a "%s" format.
        let (category, format) = unsafe { (text(category), text(message)) };
        let body = if format == "%s" {
            // SAFETY: see `Logger`.
            unsafe { text(arg) }
        } else {
            format!("<format {format:?} is not \"%s\">")
        };
        if let Ok(mut g) = log.0.lock() {
            g.push((status, category, body));
        }
    }));
}

/// The fmi2 functions this host calls.
#[allow(non_snake_case)]
pub struct Fns {
    pub GetTypesPlatform: unsafe extern "C" fn() -> *const c_char,
    pub GetVersion: unsafe extern "C" fn() -> *const c_char,
    Instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Callbacks,
        c_int,
        c_int,
    ) -> Component,
    pub FreeInstance: unsafe extern "C" fn(Component),
    pub SetDebugLogging:
        unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> Status,
    pub SetupExperiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status,
    pub EnterInitializationMode: unsafe extern "C" fn(Component) -> Status,
    pub ExitInitializationMode: unsafe extern "C" fn(Component) -> Status,
    pub GetReal: unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status,
    pub GetInteger: unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> Status,
    pub GetBoolean: unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> Status,
    pub SetReal: unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status,
    pub SetInteger: unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> Status,
    pub GetFMUstate: unsafe extern "C" fn(Component, *mut *mut c_void) -> Status,
    pub SetFMUstate: unsafe extern "C" fn(Component, *mut c_void) -> Status,
    pub FreeFMUstate: unsafe extern "C" fn(Component, *mut *mut c_void) -> Status,
    pub SerializedFMUstateSize: unsafe extern "C" fn(Component, *mut c_void, *mut usize) -> Status,
    pub SerializeFMUstate:
        unsafe extern "C" fn(Component, *mut c_void, *mut c_char, usize) -> Status,
    pub DeSerializeFMUstate:
        unsafe extern "C" fn(Component, *const c_char, usize, *mut *mut c_void) -> Status,
    pub DoStep: unsafe extern "C" fn(Component, f64, f64, c_int) -> Status,
}

/// A ScalarVariable: name, value reference, type element (`Real`, `Integer`, `Boolean`, …),
/// causality.
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub ty: String,
    pub causality: String,
}

pub struct Fmu {
    pub id: String,
    pub guid: String,
    pub vars: Vec<Var>,
    pub f: Fns,
    resource_uri: CString,
    // Dropped before the directory is removed.
    _lib: libloading::Library,
    dir: PathBuf,
}

impl Drop for Fmu {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.dir);
    }
}

/// The value of attribute `name` in the element text `elem`.
pub fn attr(elem: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = elem.find(&key)? + key.len();
    let len = elem[start..].find('"')?;
    Some(elem[start..start + len].to_string())
}

/// The ScalarVariables of a modelDescription.xml (the generated one: attributes in quotes,
/// one type element right after each ScalarVariable tag).
fn variables(xml: &str) -> Result<Vec<Var>, String> {
    let mut vars = Vec::new();
    for chunk in xml.split("<ScalarVariable").skip(1) {
        let head = &chunk[..chunk.find('>').ok_or("unterminated ScalarVariable")?];
        let body = chunk[head.len() + 1..].trim_start();
        let ty = body
            .strip_prefix('<')
            .and_then(|b| b.split([' ', '/', '>']).next())
            .ok_or("a ScalarVariable without a type element")?;
        vars.push(Var {
            name: attr(head, "name").ok_or("a ScalarVariable without a name")?,
            vr: attr(head, "valueReference")
                .and_then(|v| v.parse().ok())
                .ok_or("a ScalarVariable without a valueReference")?,
            ty: ty.to_string(),
            causality: attr(head, "causality").unwrap_or_else(|| "local".into()),
        });
    }
    Ok(vars)
}

/// `file:///` URI of `path` (absolute): `/` separators, every byte outside RFC 3986's
/// unreserved set and `/`, `:` percent-encoded (UTF-8).
pub fn file_uri(path: &Path) -> String {
    let s = path.to_string_lossy().replace('\\', "/");
    let mut uri = String::from("file://");
    if !s.starts_with('/') {
        uri.push('/');
    }
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/:".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

impl Fmu {
    /// Unpacks `<dir>/<id>.fmu` (its modelDescription.xml and this platform's binary) and
    /// loads the binary.
    pub fn load(fmu_dir: &Path, id: &str) -> Result<Self, String> {
        let path = fmu_dir.join(format!("{id}.fmu"));
        let file = fs::File::open(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut read = |name: &str| -> Result<Vec<u8>, String> {
            let mut entry = zip
                .by_name(name)
                .map_err(|e| format!("{}: {name}: {e}", path.display()))?;
            let mut bytes = Vec::new();
            entry.read_to_end(&mut bytes).map_err(|e| e.to_string())?;
            Ok(bytes)
        };
        let xml = String::from_utf8(read("modelDescription.xml")?).map_err(|e| e.to_string())?;
        let binary_name = format!("binaries/{}/{id}.{}", PLATFORM.0, PLATFORM.1);
        let binary = read(&binary_name)?;
        // A directory name with non-ASCII characters: the resource URI must carry UTF-8.
        let dir = std::env::temp_dir().join(format!(
            "fw-platform-h\u{f4}te-\u{3bc}-{}-{id}",
            std::process::id()
        ));
        let bin_dir = dir.join("binaries").join(PLATFORM.0);
        fs::create_dir_all(&bin_dir).map_err(|e| format!("{}: {e}", bin_dir.display()))?;
        fs::create_dir_all(dir.join("resources")).map_err(|e| e.to_string())?;
        let lib_path = bin_dir.join(format!("{id}.{}", PLATFORM.1));
        fs::write(&lib_path, binary).map_err(|e| e.to_string())?;
        fs::write(dir.join("modelDescription.xml"), &xml).map_err(|e| e.to_string())?;
        let guid = attr(&xml, "guid").ok_or("modelDescription.xml has no guid")?;
        let model_identifier = xml
            .split("<CoSimulation")
            .nth(1)
            .and_then(|c| attr(c, "modelIdentifier"))
            .ok_or("modelDescription.xml has no CoSimulation modelIdentifier")?;
        if model_identifier != id {
            return Err(format!("modelIdentifier {model_identifier}, expected {id}"));
        }
        let resources = std::path::absolute(dir.join("resources")).map_err(|e| e.to_string())?;
        let resource_uri = CString::new(file_uri(&resources)).map_err(|e| e.to_string())?;
        // SAFETY: loading the FMU's library runs its initializers, which is what an importer
        // does; the library is ours.
        let lib = unsafe { libloading::Library::new(&lib_path) }
            .map_err(|e| format!("cannot load {}: {e}", lib_path.display()))?;
        for name in fmi2_link::FMI2_FUNCTIONS {
            // SAFETY: only resolved, not called.
            unsafe { lib.get::<*const c_void>(name.as_bytes()) }
                .map_err(|e| format!("{id}: {name} is not exported: {e}"))?;
        }
        macro_rules! sym {
            ($name:literal) => {
                // SAFETY: the symbol is the FMI 2.0 function of that name, whose C signature
                // the field declares.
                *unsafe { lib.get(concat!("fmi2", $name).as_bytes()) }
                    .map_err(|e| format!("{id}: fmi2{}: {e}", $name))?
            };
        }
        let f = Fns {
            GetTypesPlatform: sym!("GetTypesPlatform"),
            GetVersion: sym!("GetVersion"),
            Instantiate: sym!("Instantiate"),
            FreeInstance: sym!("FreeInstance"),
            SetDebugLogging: sym!("SetDebugLogging"),
            SetupExperiment: sym!("SetupExperiment"),
            EnterInitializationMode: sym!("EnterInitializationMode"),
            ExitInitializationMode: sym!("ExitInitializationMode"),
            GetReal: sym!("GetReal"),
            GetInteger: sym!("GetInteger"),
            GetBoolean: sym!("GetBoolean"),
            SetReal: sym!("SetReal"),
            SetInteger: sym!("SetInteger"),
            GetFMUstate: sym!("GetFMUstate"),
            SetFMUstate: sym!("SetFMUstate"),
            FreeFMUstate: sym!("FreeFMUstate"),
            SerializedFMUstateSize: sym!("SerializedFMUstateSize"),
            SerializeFMUstate: sym!("SerializeFMUstate"),
            DeSerializeFMUstate: sym!("DeSerializeFMUstate"),
            DoStep: sym!("DoStep"),
        };
        Ok(Self {
            id: id.to_string(),
            guid,
            vars: variables(&xml)?,
            f,
            resource_uri,
            _lib: lib,
            dir,
        })
    }

    pub fn resource_uri(&self) -> &str {
        self.resource_uri.to_str().unwrap_or_default()
    }

    /// The value reference of variable `name`.
    pub fn vr(&self, name: &str) -> Result<u32, String> {
        self.vars
            .iter()
            .find(|v| v.name == name)
            .map(|v| v.vr)
            .ok_or_else(|| format!("{}: no variable {name}", self.id))
    }

    /// A Co-Simulation instance logging into `log` (event messages on).
    pub fn instantiate(&self, name: &str, log: &Log) -> Result<Component, String> {
        // Valid for the whole run (the FMU may keep the pointer until fmi2FreeInstance).
        let cb: &'static Callbacks = Box::leak(Box::new(Callbacks {
            logger: Some(host_logger),
            allocate: Some(host_calloc),
            free: Some(host_free),
            step_finished: None,
            env: log as *const Log as *mut c_void,
        }));
        let name_c = CString::new(name).map_err(|e| e.to_string())?;
        let guid = CString::new(self.guid.as_str()).map_err(|e| e.to_string())?;
        // SAFETY: valid strings and callbacks; the FMU copies what it keeps (FMI 2.0).
        let c = unsafe {
            (self.f.Instantiate)(
                name_c.as_ptr(),
                1,
                guid.as_ptr(),
                self.resource_uri.as_ptr(),
                cb,
                0,
                1,
            )
        };
        if c.is_null() {
            return Err(format!("{}: fmi2Instantiate returned NULL", self.id));
        }
        Ok(c)
    }
}

/// A static C string returned by the FMU.
pub fn c_str(p: *const c_char) -> String {
    // SAFETY: the FMU returns a static NUL-terminated string (or NULL).
    unsafe { text(p) }
}
