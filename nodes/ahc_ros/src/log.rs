//! Node logging: `/rosout` plus stderr in the ROS console format.
//!
//! A [`Logger`] carries a logger name (the node's is its fully qualified name
//! with `.` for `/`, e.g. `x.demo`; children add `.suffix`). Its level is the
//! most specific `--log-level name:=LEVEL` on it or an ancestor, else
//! `--log-level LEVEL`, else INFO, as rcutils does.
//!
//! Each line goes to `/rosout` (`rcl_interfaces/msg/Log`, QoS as rcl's
//! rosout: reliable, transient local, depth 1000, lifespan 10 s) and to stderr
//! as `[INFO] [1734200000.123456789] [x.demo]: message`. The stderr format can
//! be changed with `RCUTILS_CONSOLE_OUTPUT_FORMAT` (tokens `{severity}`,
//! `{name}`, `{message}`, `{time}`, `{time_as_nanoseconds}`, `{file_name}`,
//! `{function_name}`, `{line_number}`). Stamps are wall time, as in rcl.
//!
//! Use the macros: `ros_info!(node.logger(), "flow {q:.3} m3/s")`.

use crate::time::{to_ros2, Time, TimeExt};
use ros2_client::{Log, Publisher};
use std::fmt;
use std::io::Write;
use std::sync::{Arc, OnceLock};

/// Log severity, as rcutils defines it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum LogLevel {
    /// Inherit (only meaningful for a per-logger setting).
    Unset = 0,
    Debug = 10,
    Info = 20,
    Warn = 30,
    Error = 40,
    Fatal = 50,
}

impl LogLevel {
    /// Case-insensitive `debug`, `info`, `warn` (`warning`), `error`, `fatal`, `unset`.
    pub fn parse(s: &str) -> Option<LogLevel> {
        Some(match s.to_ascii_lowercase().as_str() {
            "unset" => LogLevel::Unset,
            "debug" => LogLevel::Debug,
            "info" => LogLevel::Info,
            "warn" | "warning" => LogLevel::Warn,
            "error" => LogLevel::Error,
            "fatal" => LogLevel::Fatal,
            _ => return None,
        })
    }

    /// `DEBUG`, `INFO`, ... as the console prints it.
    pub fn as_str(self) -> &'static str {
        match self {
            LogLevel::Unset => "UNSET",
            LogLevel::Debug => "DEBUG",
            LogLevel::Info => "INFO",
            LogLevel::Warn => "WARN",
            LogLevel::Error => "ERROR",
            LogLevel::Fatal => "FATAL",
        }
    }
}

impl fmt::Display for LogLevel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Where log lines go and which levels pass.
pub(crate) struct LogShared {
    default_level: LogLevel,
    /// `--log-level name:=LEVEL`; later entries win for the same name.
    levels: Vec<(String, LogLevel)>,
    rosout_enabled: bool,
    stdout: bool,
    format: String,
    rosout: OnceLock<Publisher<Log>>,
}

const DEFAULT_FORMAT: &str = "[{severity}] [{time}] [{name}]: {message}";

/// A named logger of a node. Cheap to clone, `Send + Sync`.
#[derive(Clone)]
pub struct Logger {
    name: Arc<str>,
    level: LogLevel,
    shared: Arc<LogShared>,
}

impl Logger {
    pub(crate) fn new(
        name: &str,
        default_level: Option<LogLevel>,
        levels: Vec<(String, LogLevel)>,
        rosout_enabled: bool,
        stdout: bool,
    ) -> Logger {
        let format = std::env::var("RCUTILS_CONSOLE_OUTPUT_FORMAT")
            .ok()
            .filter(|f| !f.is_empty())
            .unwrap_or_else(|| DEFAULT_FORMAT.to_string());
        let shared = Arc::new(LogShared {
            default_level: match default_level {
                None | Some(LogLevel::Unset) => LogLevel::Info,
                Some(l) => l,
            },
            levels,
            rosout_enabled,
            stdout,
            format,
            rosout: OnceLock::new(),
        });
        Logger::named(name, shared)
    }

    fn named(name: &str, shared: Arc<LogShared>) -> Logger {
        let level = effective_level(name, shared.default_level, &shared.levels);
        Logger { name: name.into(), level, shared }
    }

    /// A logger printing to stderr only (for tools and tests without a node).
    pub fn stderr_only(name: &str, level: LogLevel) -> Logger {
        Logger::new(name, Some(level), Vec::new(), false, true)
    }

    pub(crate) fn set_rosout(&self, publisher: Publisher<Log>) {
        let _ = self.shared.rosout.set(publisher);
    }

    /// The logger name (`x.demo`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// A child logger, `<name>.<suffix>`, with its own level lookup.
    pub fn child(&self, suffix: &str) -> Logger {
        Logger::named(&format!("{}.{suffix}", self.name), Arc::clone(&self.shared))
    }

    /// The effective level of this logger.
    pub fn level(&self) -> LogLevel {
        self.level
    }

    pub fn enabled(&self, level: LogLevel) -> bool {
        level >= self.level && level != LogLevel::Unset
    }

    /// Logs with a source location (what the macros call).
    pub fn log_at(&self, level: LogLevel, args: fmt::Arguments<'_>, file: &str, function: &str, line: u32) {
        if !self.enabled(level) {
            return;
        }
        let msg = args.to_string();
        let stamp = Time::now_wall();
        if self.shared.stdout {
            let text = render(&self.shared.format, level, &self.name, &msg, stamp, file, function, line);
            let _ = writeln!(std::io::stderr().lock(), "{text}");
        }
        if self.shared.rosout_enabled {
            if let Some(p) = self.shared.rosout.get() {
                let _ = p.publish(Log {
                    stamp: to_ros2(stamp),
                    level: level as u8,
                    name: self.name.to_string(),
                    msg,
                    file: file.to_string(),
                    function: function.to_string(),
                    line,
                });
            }
        }
    }

    pub fn log(&self, level: LogLevel, msg: impl fmt::Display) {
        self.log_at(level, format_args!("{msg}"), "", "", 0);
    }
    pub fn debug(&self, msg: impl fmt::Display) {
        self.log(LogLevel::Debug, msg)
    }
    pub fn info(&self, msg: impl fmt::Display) {
        self.log(LogLevel::Info, msg)
    }
    pub fn warn(&self, msg: impl fmt::Display) {
        self.log(LogLevel::Warn, msg)
    }
    pub fn error(&self, msg: impl fmt::Display) {
        self.log(LogLevel::Error, msg)
    }
    pub fn fatal(&self, msg: impl fmt::Display) {
        self.log(LogLevel::Fatal, msg)
    }
}

impl fmt::Debug for Logger {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Logger").field("name", &self.name).field("level", &self.level).finish()
    }
}

/// The most specific setting on `name` or a `.`-ancestor, else the default.
fn effective_level(name: &str, default: LogLevel, levels: &[(String, LogLevel)]) -> LogLevel {
    let mut candidate = name;
    loop {
        if let Some((_, l)) = levels.iter().rev().find(|(n, l)| n == candidate && *l != LogLevel::Unset) {
            return *l;
        }
        match candidate.rsplit_once('.') {
            Some((parent, _)) => candidate = parent,
            None => return default,
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn render(
    format: &str,
    level: LogLevel,
    name: &str,
    msg: &str,
    stamp: Time,
    file: &str,
    function: &str,
    line: u32,
) -> String {
    let mut out = String::with_capacity(format.len() + msg.len() + 32);
    let mut rest = format;
    while let Some(start) = rest.find('{') {
        out.push_str(&rest[..start]);
        let after = &rest[start + 1..];
        let Some(end) = after.find('}') else {
            out.push_str(&rest[start..]);
            return out;
        };
        match &after[..end] {
            "severity" => out.push_str(level.as_str()),
            "name" => out.push_str(name),
            "message" => out.push_str(msg),
            "time" => out.push_str(&stamp.display()),
            "time_as_nanoseconds" => out.push_str(&stamp.to_nanos().to_string()),
            "file_name" => out.push_str(file),
            "function_name" => out.push_str(function),
            "line_number" => out.push_str(&line.to_string()),
            other => {
                out.push('{');
                out.push_str(other);
                out.push('}');
            }
        }
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    out
}

/// Sends RustDDS and ros2-client `log` records to stderr
/// (`--enable-external-lib-logs`). Installs once per process.
pub(crate) fn install_external_lib_logger(level: LogLevel) {
    struct Stderr(::log::LevelFilter);
    impl ::log::Log for Stderr {
        fn enabled(&self, m: &::log::Metadata) -> bool {
            m.level() <= self.0
        }
        fn log(&self, r: &::log::Record) {
            if self.enabled(r.metadata()) {
                let level = match r.level() {
                    ::log::Level::Error => "ERROR",
                    ::log::Level::Warn => "WARN",
                    ::log::Level::Info => "INFO",
                    ::log::Level::Debug | ::log::Level::Trace => "DEBUG",
                };
                let _ = writeln!(
                    std::io::stderr().lock(),
                    "[{level}] [{}] [{}]: {}",
                    Time::now_wall().display(),
                    r.target(),
                    r.args()
                );
            }
        }
        fn flush(&self) {}
    }
    let filter = match level {
        LogLevel::Unset | LogLevel::Info => ::log::LevelFilter::Info,
        LogLevel::Debug => ::log::LevelFilter::Debug,
        LogLevel::Warn => ::log::LevelFilter::Warn,
        LogLevel::Error | LogLevel::Fatal => ::log::LevelFilter::Error,
    };
    if ::log::set_boxed_logger(Box::new(Stderr(filter))).is_ok() {
        ::log::set_max_level(filter);
    }
}

/// `ros_log!(logger, LogLevel::Info, "fmt", args..)`
#[macro_export]
macro_rules! ros_log {
    ($logger:expr, $level:expr, $($arg:tt)+) => {{
        let logger: &$crate::Logger = &$logger;
        if logger.enabled($level) {
            logger.log_at($level, format_args!($($arg)+), file!(), module_path!(), line!());
        }
    }};
}

/// `ros_debug!(node.logger(), "fmt", args..)`
#[macro_export]
macro_rules! ros_debug {
    ($logger:expr, $($arg:tt)+) => { $crate::ros_log!($logger, $crate::LogLevel::Debug, $($arg)+) };
}
/// `ros_info!(node.logger(), "fmt", args..)`
#[macro_export]
macro_rules! ros_info {
    ($logger:expr, $($arg:tt)+) => { $crate::ros_log!($logger, $crate::LogLevel::Info, $($arg)+) };
}
/// `ros_warn!(node.logger(), "fmt", args..)`
#[macro_export]
macro_rules! ros_warn {
    ($logger:expr, $($arg:tt)+) => { $crate::ros_log!($logger, $crate::LogLevel::Warn, $($arg)+) };
}
/// `ros_error!(node.logger(), "fmt", args..)`
#[macro_export]
macro_rules! ros_error {
    ($logger:expr, $($arg:tt)+) => { $crate::ros_log!($logger, $crate::LogLevel::Error, $($arg)+) };
}
/// `ros_fatal!(node.logger(), "fmt", args..)`
#[macro_export]
macro_rules! ros_fatal {
    ($logger:expr, $($arg:tt)+) => { $crate::ros_log!($logger, $crate::LogLevel::Fatal, $($arg)+) };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_follow_the_logger_hierarchy() {
        let levels = vec![
            ("x".to_string(), LogLevel::Warn),
            ("x.demo.io".to_string(), LogLevel::Debug),
            ("x.demo".to_string(), LogLevel::Unset),
        ];
        assert_eq!(effective_level("x.demo", LogLevel::Info, &levels), LogLevel::Warn);
        assert_eq!(effective_level("x.demo.io", LogLevel::Info, &levels), LogLevel::Debug);
        assert_eq!(effective_level("x.demo.io.deep", LogLevel::Info, &levels), LogLevel::Debug);
        assert_eq!(effective_level("y", LogLevel::Error, &levels), LogLevel::Error);
        assert_eq!(effective_level("xy", LogLevel::Error, &levels), LogLevel::Error);
        let later_wins = vec![("a".to_string(), LogLevel::Warn), ("a".to_string(), LogLevel::Debug)];
        assert_eq!(effective_level("a", LogLevel::Info, &later_wins), LogLevel::Debug);
    }

    #[test]
    fn logger_levels_and_children() {
        let l = Logger::new("x.demo", Some(LogLevel::Warn), vec![("x.demo.io".into(), LogLevel::Debug)], false, false);
        assert!(!l.enabled(LogLevel::Info) && l.enabled(LogLevel::Error));
        let c = l.child("io");
        assert_eq!(c.name(), "x.demo.io");
        assert!(c.enabled(LogLevel::Debug));
        let d = Logger::new("n", None, vec![], false, false);
        assert_eq!(d.level(), LogLevel::Info);
        // The macros compile against a logger expression.
        ros_info!(d, "hidden {}", 1);
        ros_debug!(&d.child("c"), "hidden");
    }

    #[test]
    fn console_format_matches_ros() {
        let line =
            render(DEFAULT_FORMAT, LogLevel::Info, "x.demo", "hello", Time { sec: 12, nanosec: 5 }, "f.rs", "m", 3);
        assert_eq!(line, "[INFO] [12.000000005] [x.demo]: hello");
        let line = render(
            "{severity} {file_name}:{line_number} {function_name} {time_as_nanoseconds} {odd} {",
            LogLevel::Warn,
            "n",
            "m",
            Time { sec: 1, nanosec: 0 },
            "f.rs",
            "fun",
            7,
        );
        assert_eq!(line, "WARN f.rs:7 fun 1000000000 {odd} {");
    }

    #[test]
    fn level_names_parse_case_insensitively() {
        assert_eq!(LogLevel::parse("DEBUG"), Some(LogLevel::Debug));
        assert_eq!(LogLevel::parse("Warning"), Some(LogLevel::Warn));
        assert_eq!(LogLevel::parse("unset"), Some(LogLevel::Unset));
        assert_eq!(LogLevel::parse("verbose"), None);
        assert!(LogLevel::Debug < LogLevel::Fatal);
    }
}
