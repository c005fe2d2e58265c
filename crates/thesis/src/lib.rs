#![doc = include_str!("../README.md")]

pub mod documents;
pub mod report;
pub mod study;

/// An error in what the user gave (a scenario key, a plant name, a file): the command line prints it as
/// `error: ...` and exits with code 2.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}
