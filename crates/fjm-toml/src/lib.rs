//! # fjm-toml
//!
//! The one strict TOML reader of fjm's files (drive files, scenarios).
//!
//! - [`parse`]: a document as a spanned table, or a [`SyntaxError`] with line, column and the
//!   text at fault (a duplicate table or key is named).
//! - [`from_str`]: a serde type from TOML text through a deserializer that knows the dotted
//!   key path and the span of every value, so an [`Error`] is typed ([`ErrorKind`]: unknown
//!   key with a suggestion, missing key, wrong type, unknown variant, number out of range …)
//!   and names the key and its line and column, without reading serde's message text.
//! - [`KeyIndex`]: the location of any dotted key path of a document, for errors found after
//!   parsing (a value out of range).
//! - [`Location`], [`closest`]: line/column and "did you mean".
//!
//! ```
//! #[derive(serde::Deserialize, Debug)]
//! #[serde(deny_unknown_fields)]
//! struct Timing { duration: f64 }
//! #[derive(serde::Deserialize, Debug)]
//! #[serde(deny_unknown_fields)]
//! struct Doc { timing: Timing }
//! let e = fjm_toml::from_str::<Doc>("[timing]\nduraton = 1.0\n").unwrap_err();
//! assert_eq!(e.path, "timing.duraton");
//! assert_eq!(e.location.unwrap().line, 2);
//! assert!(e.to_string().contains("did you mean `duration`"), "{e}");
//! ```

#![warn(missing_docs)]

mod de;
mod document;
mod location;
mod value;
mod values;

pub use de::{from_str, Error, ErrorKind, Found};
pub use document::{parse, KeyIndex, SyntaxError};
pub use location::{abbreviate, closest, levenshtein, Location};
pub use value::ValueDeserializer;
pub use values::NumberOrList;
