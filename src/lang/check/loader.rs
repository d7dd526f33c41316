//! Reading what `use` names: the standard library (built in, or `RELAY_STDLIB`) and
//! files on disk, bounded.

use std::path::{Path, PathBuf};

/// A standard module's text, and the file it came from when `RELAY_STDLIB` supplied it.
pub type StdModule = (String, Option<PathBuf>);

/// Reads the text of imported files.
pub trait Loader {
    /// Text of `use std/NAME`: `Ok(None)` if there is no such module, `Err` if the
    /// standard library itself cannot be read.
    fn std(&self, name: &str) -> Result<Option<StdModule>, String>;
    /// Text of a file on disk.
    fn file(&self, path: &Path) -> Result<String, String>;
}

/// The standard library shipped inside the binary (overridable by `RELAY_STDLIB`).
pub struct FsLoader;

const STDLIB: &[(&str, &str)] = &[
    ("earth", include_str!("../../../stdlib/earth.relay")),
    ("thesis", include_str!("../../../stdlib/thesis.relay")),
];

/// The text of standard library module `name` as shipped in the binary.
pub fn std_text(name: &str) -> Option<&'static str> {
    STDLIB.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Names of the standard library modules.
pub fn std_names() -> Vec<&'static str> {
    STDLIB.iter().map(|(n, _)| *n).collect()
}

impl Loader for FsLoader {
    fn std(&self, name: &str) -> Result<Option<StdModule>, String> {
        if let Some(dir) = std::env::var_os("RELAY_STDLIB").filter(|d| !d.is_empty()) {
            let dir = PathBuf::from(dir);
            if !dir.is_dir() {
                return Err(format!(
                    "RELAY_STDLIB is `{}`, which is not a folder",
                    dir.display()
                ));
            }
            let path = dir.join(format!("{name}.relay"));
            if path.exists() {
                let text = crate::files::read_source(&path)?;
                return Ok(Some((text, Some(path))));
            }
        }
        Ok(STDLIB
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| (t.to_string(), None)))
    }

    fn file(&self, path: &Path) -> Result<String, String> {
        crate::files::read_named_source(path)
    }
}
