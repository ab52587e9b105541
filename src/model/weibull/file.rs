//! The fit file: JSON, strict reader, atomic writer (`docs/weibull.md` has every field).

use super::WeibullError;
use crate::model::table::Generator;
use crate::params::ParamSet;
use serde::{Deserialize, Serialize};
use std::io::Read;
use std::path::Path;

/// Value of the `format` field.
pub const FORMAT_NAME: &str = "wallimpact-weibull";
/// The one `format_version` this reader reads (and the writer writes).
pub const FORMAT_VERSION: u32 = 1;
/// Files larger than this are refused before they are read (a fit file is ≈ 2 kB).
pub const MAX_FILE_BYTES: u64 = 1024 * 1024;
/// The one energy definition λ refers to; a file with another is refused, since its λ would
/// mean something else.
pub const ENERGY_DEFINITION: &str = "E* = E_imp / E_adh; E_imp = 1/2 m_carrier (V sin theta)^2; \
     E_adh = N_API * W_adh; W_adh = Bradley work from the Eq. 12 overlap to the DEM adhesion cut-off \
     minus the Hertz energy stored at that overlap";

/// What is wrong with a fit file (the file's name is in [`WeibullError::File`]). Text copied
/// from the file or from the JSON parser is kept as text, shortened, so that the error stays
/// `Clone` and `PartialEq` like the rest of the model errors.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FileProblem {
    #[error("file not found")]
    NotFound,
    #[error("cannot read the file: {0}")]
    Unreadable(String),
    #[error("file is {bytes} bytes, over the limit of {MAX_FILE_BYTES} bytes for a fit file")]
    TooLarge { bytes: u64 },
    #[error("file is empty")]
    Empty,
    #[error("not valid JSON: {0} (a number too large for f64: JSON cannot hold NaN or infinity)")]
    NumberOutOfRange(String),
    #[error("file is truncated: {0}")]
    Truncated(String),
    #[error("not valid JSON: {0}")]
    NotJson(String),
    #[error("not a Weibull fit file: the top level is not a JSON object")]
    NotAnObject,
    #[error("not a Weibull fit file: field `format` is {0}, expected \"{FORMAT_NAME}\"")]
    WrongFormat(String),
    #[error("not a Weibull fit file: no field `format` (expected \"{FORMAT_NAME}\")")]
    NoFormat,
    #[error("unsupported format_version {0} (this reader reads version {FORMAT_VERSION})")]
    UnsupportedVersion(String),
    #[error("missing field `format_version`")]
    NoFormatVersion,
    #[error("malformed fit file: {0}")]
    Malformed(String),
    #[error("unknown field `{0}`")]
    UnknownField(String),
    #[error("`energy_definition` is \"{0}\", but this reader's λ refers to \"{ENERGY_DEFINITION}\"")]
    EnergyDefinition(String),
    #[error("`{0}` is empty")]
    EmptyField(&'static str),
    #[error("`{name}` must lie in [0, 1], got {value}")]
    NotAFraction { name: &'static str, value: f64 },
    #[error("`fitted_to.nodes_used` is 0")]
    NoNodesUsed,
    #[error("`fitted_to.spin_y_rad_s` is not finite")]
    SpinNotFinite,
    /// The file's parameter set or λ, k are unusable (the reason as [`WeibullError::Invalid`] has it).
    #[error("{0}")]
    Invalid(String),
    #[error("refusing to write an invalid fit: {0}")]
    RefuseInvalidFile(Box<FileProblem>),
    #[error("refusing to write an invalid fit: {0}")]
    RefuseInvalidModel(Box<WeibullError>),
    #[error("cannot write: {0}")]
    Write(crate::fileio::WriteError),
}

/// What a fit was made from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FittedTo {
    /// The table file as given to the fit command.
    pub table: String,
    /// The table's checksum (`docs/table-format.md`).
    pub checksum: String,
    /// Number of table nodes used (speed > 0, angle > 0, w_y = `spin_y_rad_s`).
    pub nodes_used: u64,
    /// The spin of the nodes used [rad/s] (0: the model ignores spin).
    pub spin_y_rad_s: f64,
}

/// How well the fit matches the nodes it was fitted to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitSummary {
    /// Root mean square of η_fit − η_table over the nodes used.
    pub rmse: f64,
    /// Largest |η_fit − η_table| over the nodes used.
    pub max_abs_error: f64,
    /// How the fit was made.
    pub method: String,
}

/// The serialized fit, field order = file order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeibullFile {
    pub format: String,
    pub format_version: u32,
    pub params: ParamSet,
    pub wall: String,
    pub scale_lambda: f64,
    pub shape_k: f64,
    pub energy_definition: String,
    pub fitted_to: FittedTo,
    pub fit: FitSummary,
    pub generator: Generator,
}

use crate::fileio::excerpt;

/// The first key of `input` (a path like `params.carrier.colour`) that `known` lacks, if any.
/// `known` is the parsed file serialized again: serde has already checked types, so what is
/// in the input and not in the re-serialization is a field this reader does not know (this
/// also reaches inside `params`, whose type accepts unknown fields on its own).
fn unknown_key(input: &serde_json::Value, known: &serde_json::Value, at: &str) -> Option<String> {
    use serde_json::Value::Object;
    match (input, known) {
        (Object(a), Object(b)) => a.iter().find_map(|(k, v)| {
            let path = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
            match b.get(k) {
                None => Some(path),
                Some(w) => unknown_key(v, w, &path),
            }
        }),
        _ => None,
    }
}

/// Parse and check a fit file's bytes (the caller adds the file).
pub(crate) fn parse(bytes: &[u8]) -> Result<WeibullFile, FileProblem> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(FileProblem::TooLarge { bytes: bytes.len() as u64 });
    }
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(FileProblem::Empty);
    }
    let value: serde_json::Value = serde_json::from_slice(bytes).map_err(|e| {
        let s = e.to_string();
        if s.contains("number out of range") {
            FileProblem::NumberOutOfRange(s)
        } else if e.is_eof() {
            FileProblem::Truncated(s)
        } else {
            FileProblem::NotJson(s)
        }
    })?;
    let obj = value.as_object().ok_or(FileProblem::NotAnObject)?;
    match obj.get("format") {
        Some(serde_json::Value::String(s)) if s == FORMAT_NAME => {}
        Some(v) => return Err(FileProblem::WrongFormat(excerpt(&v.to_string()))),
        None => return Err(FileProblem::NoFormat),
    }
    match obj.get("format_version") {
        Some(v) if v.as_u64() == Some(FORMAT_VERSION as u64) => {}
        Some(v) => return Err(FileProblem::UnsupportedVersion(excerpt(&v.to_string()))),
        None => return Err(FileProblem::NoFormatVersion),
    }
    let malformed = |e: serde_json::Error| FileProblem::Malformed(e.to_string());
    let f: WeibullFile = serde_json::from_value(value.clone()).map_err(malformed)?;
    let again = serde_json::to_value(&f).map_err(malformed)?;
    if let Some(k) = unknown_key(&value, &again, "") {
        return Err(FileProblem::UnknownField(excerpt(&k)));
    }
    check(&f)?;
    Ok(f)
}

/// Everything but the model constants (which [`super::Weibull::new`] checks).
fn check(f: &WeibullFile) -> Result<(), FileProblem> {
    if f.energy_definition != ENERGY_DEFINITION {
        return Err(FileProblem::EnergyDefinition(excerpt(&f.energy_definition)));
    }
    if f.wall.trim().is_empty() {
        return Err(FileProblem::EmptyField("wall"));
    }
    if f.generator.name.trim().is_empty() {
        return Err(FileProblem::EmptyField("generator.name"));
    }
    let q = &f.fit;
    for (name, x) in [("fit.rmse", q.rmse), ("fit.max_abs_error", q.max_abs_error)] {
        if !(x.is_finite() && (0.0..=1.0).contains(&x)) {
            return Err(FileProblem::NotAFraction { name, value: x });
        }
    }
    if f.fitted_to.nodes_used == 0 {
        return Err(FileProblem::NoNodesUsed);
    }
    if !f.fitted_to.spin_y_rad_s.is_finite() {
        return Err(FileProblem::SpinNotFinite);
    }
    Ok(())
}

/// Read a fit file: bounded (never more than [`MAX_FILE_BYTES`] + 1 bytes), then [`parse`].
pub(crate) fn read(path: &Path) -> Result<WeibullFile, WeibullError> {
    let file = path.display().to_string();
    let err = |problem: FileProblem| WeibullError::File { file: file.clone(), problem };
    let io = |e: std::io::Error| match e.kind() {
        std::io::ErrorKind::NotFound => FileProblem::NotFound,
        _ => FileProblem::Unreadable(e.to_string()),
    };
    let f = std::fs::File::open(path).map_err(|e| err(io(e)))?;
    if let Ok(m) = f.metadata() {
        if m.is_dir() {
            return Err(err(FileProblem::Unreadable("it is a directory".into())));
        }
        if m.len() > MAX_FILE_BYTES {
            return Err(err(FileProblem::TooLarge { bytes: m.len() }));
        }
    }
    let mut bytes = Vec::new();
    f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(|e| err(io(e)))?;
    parse(&bytes).map_err(err)
}

impl WeibullFile {
    /// Pretty JSON (floats in shortest round-trip form), newline-terminated.
    pub fn to_json_vec(&self) -> Vec<u8> {
        let mut v = serde_json::to_vec_pretty(self).expect("a fit file serializes");
        v.push(b'\n');
        v
    }

    /// Check the file as the reader would, then write it atomically (temporary file in the
    /// same directory, then rename), so a reader never sees half a file.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), WeibullError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let err = |problem: FileProblem| WeibullError::File { file: name.clone(), problem };
        let bytes = self.to_json_vec();
        // What is written must read back: the same checks as `Weibull::load`.
        parse(&bytes).map_err(|p| err(FileProblem::RefuseInvalidFile(Box::new(p))))?;
        super::Weibull::new(&self.params, self.scale_lambda, self.shape_k)
            .map_err(|e| err(FileProblem::RefuseInvalidModel(Box::new(e))))?;
        crate::fileio::write_atomic(path, &bytes).map_err(|p| err(FileProblem::Write(p)))
    }
}
