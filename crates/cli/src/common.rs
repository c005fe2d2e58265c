//! Pieces every subcommand shares: the `--config`/`--json` flags, input errors (exit code 2), JSON helpers.

use std::path::{Path, PathBuf};

use std::io::Write;

use cefas_lti::problem_file::ProblemFile;
use cefas_plant::params::PlantParams;

use serde_json::Value;

/// Flags every subcommand takes.
#[derive(Debug, Clone, clap::Args, Default)]
pub struct CommonArgs {
    /// TOML scenario file whose keys override the defaults of this subcommand (unknown keys are an error).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Print machine-readable JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// An error in what the user gave (file, option, value): printed as `error: ...` with exit code 2. The one
/// input-error type of the workspace, the study's.
pub use cefas_thesis::InputError;

/// Builds an input error (exit code 2) as an `anyhow::Error`.
pub fn input_error(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(InputError(msg.into()))
}

/// Reads a model file; any problem is an input error naming the file and the field.
pub fn read_model(path: &Path) -> anyhow::Result<cefas_lti::Model> {
    cefas_lti::model_file::read_model(path).map_err(|e| input_error(format!("{}: {e}", path.display())))
}

/// Reads and parses a TOML scenario into `T` (which should `#[serde(deny_unknown_fields)]`); errors name the key.
pub fn read_config<T: serde::de::DeserializeOwned>(path: &Path) -> anyhow::Result<T> {
    let s = std::fs::read_to_string(path)
        .map_err(|e| input_error(format!("cannot read config {}: {e}", path.display())))?;
    toml::from_str(&s).map_err(|e| input_error(format!("config {}: {e}", path.display())))
}

/// A float as JSON: a number, or `"inf"`, `"-inf"`, `"nan"` (`cefas_lti::export::json_f64`).
pub fn jf(x: f64) -> Value {
    cefas_lti::export::json_f64(x)
}

/// Ends the program on a failed write to standard output: quietly (exit 0) when the reader closed the pipe
/// (`cefas lti step ... | head -1`), with exit code 1 otherwise.
fn stdout_failed(e: std::io::Error) -> ! {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    eprintln!("error: writing to standard output: {e}");
    std::process::exit(1);
}

/// Writes to standard output through one locked, buffered handle (see [`stdout_failed`] for a closed pipe).
pub fn with_stdout(f: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) {
    let mut w = std::io::BufWriter::new(std::io::stdout().lock());
    if let Err(e) = f(&mut w).and_then(|_| w.flush()) {
        stdout_failed(e);
    }
}

/// Prints text to standard output (`outln!` is the `println!` of the subcommands).
pub fn out_str(s: &str) {
    with_stdout(|w| w.write_all(s.as_bytes()));
}

/// `println!` through [`out_str`]: a closed pipe ends the program quietly instead of panicking.
macro_rules! outln {
    () => { $crate::common::out_str("\n") };
    ($($arg:tt)*) => { $crate::common::out_str(&format!("{}\n", format_args!($($arg)*))) };
}

/// The stop request of long runs: the first Ctrl-C (SIGINT) sets it, so the run stops where it is and keeps what
/// it did (`cefas train` writes its checkpoint); a second one ends the program at once (exit code 130).
pub fn interrupt_flag() -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    use std::sync::{atomic::AtomicBool, atomic::Ordering::SeqCst, Arc, OnceLock};
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    let init = || {
        let flag = Arc::new(AtomicBool::new(false));
        let set = flag.clone();
        // Without a handler (one already installed by the host) Ctrl-C keeps its default: the process ends.
        let _ = ctrlc::set_handler(move || match set.swap(true, SeqCst) {
            true => std::process::exit(130),
            false => eprintln!("\ninterrupted: stopping after the current step (Ctrl-C again to quit now)"),
        });
        flag
    };
    FLAG.get_or_init(init).clone()
}

/// Prints JSON, pretty.
pub fn print_json(v: &Value) {
    with_stdout(|w| {
        serde_json::to_writer_pretty(&mut *w, v).map_err(std::io::Error::from)?;
        writeln!(w)
    });
}

/// Refuses `--config` for a subcommand whose inputs are all in its own file or flags (`why` says where).
pub fn no_config(common: &CommonArgs, cmd: &str, why: &str) -> anyhow::Result<()> {
    match &common.config {
        Some(p) => Err(input_error(format!(
            "--config {}: `{cmd}` reads no scenario ({why})",
            p.display()
        ))),
        None => Ok(()),
    }
}

/// Refuses a count above `max`: `--name N: at most MAX (why)`.
pub fn at_most(name: &str, n: usize, max: usize, why: &str) -> anyhow::Result<()> {
    if n > max {
        return Err(input_error(format!("{name} {n}: at most {max} ({why})")));
    }
    Ok(())
}

/// Reads a JSON problem file (`cefas riccati`, `cefas design`); errors name the file and the field.
pub fn read_problem(path: &Path) -> anyhow::Result<ProblemFile> {
    ProblemFile::read(path).map_err(|e| input_error(e.0))
}

/// Loads the plant parameters from `--params` or `--config` (the same TOML form); errors exit with code 2.
pub fn load_params(
    common: &CommonArgs,
    params: &Option<PathBuf>,
    preset: &Option<String>,
) -> anyhow::Result<PlantParams> {
    let path = match (params, &common.config, preset) {
        (Some(_), Some(_), _) => return Err(input_error("give either --params or --config, not both")),
        (Some(_), _, Some(_)) | (_, Some(_), Some(_)) => {
            return Err(input_error("give either --preset or a parameter file, not both"))
        }
        (None, None, Some(name)) => return PlantParams::preset(name).map_err(|e| input_error(e.to_string())),
        (Some(p), None, None) | (None, Some(p), None) => p,
        (None, None, None) => return Ok(PlantParams::default()),
    };
    PlantParams::from_file(path).map_err(|e| input_error(e.to_string()))
}
