//! The Rust structs of this crate against the `.msg` files of `msgs/ahc_msgs/msg`.
//!
//! CDR is positional, so a field out of order or of another type does not fail loudly on the
//! wire: it reads garbage. This test parses every `.msg` (fields and constants, comments
//! ignored) and fails, naming message and field, when a Rust struct's field names, types or
//! order differ, when a constant differs, when a `.msg` has no struct or a struct no `.msg`, and
//! when `CMakeLists.txt` does not list exactly the `.msg` files present.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use ahc_msgs::{MessageInfo, MESSAGES};

const PACKAGE: &str = "ahc_msgs";

const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
    "uint64", "string", "wstring",
];

#[derive(Debug, Clone, PartialEq)]
struct Field {
    line: usize,
    ros_type: String,
    name: String,
    default: Option<String>,
}

#[derive(Debug, Clone, PartialEq)]
struct Constant {
    line: usize,
    ros_type: String,
    name: String,
    value: String,
}

#[derive(Debug, Default, PartialEq)]
struct MsgDef {
    fields: Vec<Field>,
    constants: Vec<Constant>,
}

/// Strips a `#` comment, except inside a quoted string.
fn strip_comment(line: &str) -> &str {
    let mut quote: Option<char> = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), _) if c == q => quote = None,
            (None, '#') => return &line[..i],
            _ => {}
        }
    }
    line
}

/// `pkg/msg/Name` -> `pkg/Name`; a bare `Header` -> `std_msgs/Header`; a bare non-primitive
/// `Name` -> `<this package>/Name`. Array and bound suffixes (`[]`, `[3]`, `<=8`) are kept.
fn normalize_type(t: &str) -> String {
    let split = t.find(['[', '<']).unwrap_or(t.len());
    let (base, suffix) = t.split_at(split);
    let parts: Vec<&str> = base.split('/').collect();
    let base = match parts.as_slice() {
        [pkg, "msg", name] => format!("{pkg}/{name}"),
        [pkg, name] => format!("{pkg}/{name}"),
        ["Header"] => "std_msgs/Header".to_string(),
        [name] if PRIMITIVES.contains(name) => name.to_string(),
        [name] => format!("{PACKAGE}/{name}"),
        _ => base.to_string(),
    };
    format!("{base}{suffix}")
}

/// Parses a `.msg` file the way rosidl does, for what this project uses: `type name [default]`
/// fields, `type NAME=value` constants, `#` comments and blank lines.
fn parse_msg(text: &str) -> Result<MsgDef, String> {
    let mut def = MsgDef::default();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = strip_comment(raw).trim();
        if line.is_empty() {
            continue;
        }
        let (ros_type, rest) = line
            .split_once(char::is_whitespace)
            .ok_or_else(|| format!("line {line_no}: expected `type name`, got `{line}`"))?;
        let ros_type = normalize_type(ros_type);
        let rest = rest.trim();
        if let Some((name, value)) = rest.split_once('=') {
            let name = name.trim();
            if !is_constant_name(name) {
                return Err(format!("line {line_no}: constant `{name}` is not UPPER_SNAKE_CASE"));
            }
            def.constants.push(Constant {
                line: line_no,
                ros_type,
                name: name.to_string(),
                value: value.trim().to_string(),
            });
        } else {
            let (name, default) = match rest.split_once(char::is_whitespace) {
                Some((n, d)) => (n, Some(d.trim().to_string())),
                None => (rest, None),
            };
            if !is_field_name(name) {
                return Err(format!("line {line_no}: field `{name}` is not snake_case"));
            }
            def.fields.push(Field { line: line_no, ros_type, name: name.to_string(), default });
        }
    }
    Ok(def)
}

fn is_field_name(s: &str) -> bool {
    let mut c = s.chars();
    c.next().is_some_and(|f| f.is_ascii_lowercase())
        && s.chars().all(|ch| ch.is_ascii_lowercase() || ch.is_ascii_digit() || ch == '_')
        && !s.contains("__")
        && !s.ends_with('_')
}

fn is_constant_name(s: &str) -> bool {
    let mut c = s.chars();
    c.next().is_some_and(|f| f.is_ascii_uppercase())
        && s.chars().all(|ch| ch.is_ascii_uppercase() || ch.is_ascii_digit() || ch == '_')
}

/// Same constant value? Integers and floats compare by value (`0x10` = `16`), bools and strings
/// by text (strings without their quotes).
fn same_value(ros_type: &str, a: &str, b_: &str) -> bool {
    fn int(s: &str) -> Option<i128> {
        let s = s.replace('_', "");
        let (neg, s) = match s.strip_prefix('-') {
            Some(r) => (true, r.to_string()),
            None => (false, s),
        };
        let v = if let Some(h) = s.strip_prefix("0x") { i128::from_str_radix(h, 16).ok()? } else { s.parse().ok()? };
        Some(if neg { -v } else { v })
    }
    fn unquote(s: &str) -> &str {
        s.trim_matches(|c| c == '"' || c == '\'')
    }
    match ros_type {
        "float32" | "float64" => match (a.parse::<f64>(), b_.parse::<f64>()) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        },
        "bool" => {
            let b = |s: &str| match s.to_ascii_lowercase().as_str() {
                "true" | "1" => Some(true),
                "false" | "0" => Some(false),
                _ => None,
            };
            matches!((b(a), b(b_)), (Some(x), Some(y)) if x == y)
        }
        "string" | "wstring" => unquote(a) == unquote(b_),
        _ => matches!((int(a), int(b_)), (Some(x), Some(y)) if x == y),
    }
}

/// All mismatches between one `.msg` definition and one Rust message, as readable lines.
fn compare(msg: &str, def: &MsgDef, rust: &MessageInfo) -> Vec<String> {
    let mut errors = Vec::new();
    let file = format!("msg/{msg}.msg");

    let expected_type_name = format!("{PACKAGE}/msg/{msg}");
    if rust.type_name != expected_type_name {
        errors.push(format!("{msg}: Rust TYPE_NAME is `{}`, expected `{expected_type_name}`", rust.type_name));
    }
    let expected_dds = format!("{PACKAGE}::msg::dds_::{msg}_");
    if rust.dds_type_name != expected_dds {
        errors.push(format!("{msg}: Rust DDS_TYPE_NAME is `{}`, expected `{expected_dds}`", rust.dds_type_name));
    }

    // Fields: same names, same types, same order.
    let n = def.fields.len().max(rust.fields.len());
    for i in 0..n {
        match (def.fields.get(i), rust.fields.get(i)) {
            (Some(f), Some(&(rname, rtype))) => {
                if f.name != rname {
                    let hint = match rust.fields.iter().position(|r| r.0 == f.name) {
                        Some(j) => format!(" (Rust has `{}` at position {})", f.name, j + 1),
                        None => format!(" (Rust has no field `{}`)", f.name),
                    };
                    errors.push(format!(
                        "{msg}: field {} is `{} {}` in {file}:{} but `{rname}: {rtype}` in Rust{hint}",
                        i + 1,
                        f.ros_type,
                        f.name,
                        f.line
                    ));
                } else if f.ros_type != rtype {
                    errors.push(format!(
                        "{msg}: field `{}` has type `{}` in {file}:{} but `{rtype}` in Rust",
                        f.name, f.ros_type, f.line
                    ));
                }
                if let Some(d) = &f.default {
                    errors.push(format!(
                        "{msg}: field `{}` has default value `{d}` in {file}:{}; the Rust mirror does not support defaults",
                        f.name, f.line
                    ));
                }
            }
            (Some(f), None) => errors.push(format!(
                "{msg}: field `{} {}` ({file}:{}, position {}) is missing in Rust",
                f.ros_type,
                f.name,
                f.line,
                i + 1
            )),
            (None, Some(&(rname, rtype))) => {
                errors.push(format!("{msg}: Rust field `{rname}: {rtype}` (position {}) is not in {file}", i + 1))
            }
            (None, None) => unreachable!(),
        }
    }

    // Constants: same set, same types and values (order is not on the wire).
    let rust_consts: BTreeMap<&str, (&str, &str)> = rust.constants.iter().map(|&(n, t, v)| (n, (t, v))).collect();
    if rust_consts.len() != rust.constants.len() {
        errors.push(format!("{msg}: Rust lists a constant twice"));
    }
    let mut seen = BTreeMap::new();
    for c in &def.constants {
        if seen.insert(c.name.as_str(), c.line).is_some() {
            errors.push(format!("{msg}: constant `{}` defined twice in {file}", c.name));
        }
        match rust_consts.get(c.name.as_str()) {
            None => errors.push(format!(
                "{msg}: constant `{} {}={}` ({file}:{}) is missing in Rust",
                c.ros_type, c.name, c.value, c.line
            )),
            Some(&(rtype, rvalue)) => {
                if rtype != c.ros_type {
                    errors.push(format!(
                        "{msg}: constant `{}` has type `{}` in {file}:{} but `{rtype}` in Rust",
                        c.name, c.ros_type, c.line
                    ));
                } else if !same_value(rtype, &c.value, rvalue) {
                    errors.push(format!(
                        "{msg}: constant `{}` is `{}` in {file}:{} but `{rvalue}` in Rust",
                        c.name, c.value, c.line
                    ));
                }
            }
        }
    }
    for &(rname, rtype, rvalue) in rust.constants {
        if !seen.contains_key(rname) {
            errors.push(format!("{msg}: Rust constant `{rname}: {rtype} = {rvalue}` is not in {file}"));
        }
    }
    errors
}

fn package_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(PACKAGE)
}

/// `(message name, file text)` for every `.msg`, sorted.
fn msg_files() -> Vec<(String, String)> {
    let dir = package_dir().join("msg");
    let mut out = Vec::new();
    for entry in fs::read_dir(&dir).unwrap_or_else(|e| panic!("reading {}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "msg") {
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            let text = fs::read_to_string(&path).unwrap();
            out.push((name, text));
        }
    }
    out.sort();
    assert!(!out.is_empty(), "no .msg files in {}", dir.display());
    out
}

fn check_all(files: &[(String, String)], rust: &[MessageInfo]) -> Vec<String> {
    let mut errors = Vec::new();
    let by_name: BTreeMap<&str, &MessageInfo> = rust.iter().map(|m| (m.name, m)).collect();
    if by_name.len() != rust.len() {
        errors.push("a Rust message is listed twice in MESSAGES".to_string());
    }
    for (name, text) in files {
        let def = match parse_msg(text) {
            Ok(d) => d,
            Err(e) => {
                errors.push(format!("{name}: msg/{name}.msg does not parse: {e}"));
                continue;
            }
        };
        match by_name.get(name.as_str()) {
            None => errors.push(format!(
                "{name}: msg/{name}.msg has no Rust struct (add it to the ros_messages! block of src/lib.rs)"
            )),
            Some(rust) => errors.extend(compare(name, &def, rust)),
        }
    }
    for m in rust {
        if m.package != PACKAGE {
            errors.push(format!("{}: Rust message of package `{}` in MESSAGES", m.name, m.package));
        }
        if !files.iter().any(|(n, _)| n == m.name) {
            errors.push(format!("{}: Rust struct has no msg/{}.msg", m.name, m.name));
        }
    }
    errors
}

fn report(errors: &[String]) {
    if !errors.is_empty() {
        panic!(
            "{} mismatch(es) between msgs/ahc_msgs/msg and the Rust structs of msgs/ahc_msgs_rs:\n  {}",
            errors.len(),
            errors.join("\n  ")
        );
    }
}

#[test]
fn rust_structs_match_msg_files() {
    report(&check_all(&msg_files(), MESSAGES));
}

#[test]
fn cmakelists_lists_every_msg_file() {
    let cmake = fs::read_to_string(package_dir().join("CMakeLists.txt")).unwrap();
    let mut listed: Vec<String> = Vec::new();
    for line in cmake.lines() {
        let line = line.split('#').next().unwrap();
        for tok in line.split(|c: char| c.is_whitespace() || c == '"' || c == '(' || c == ')') {
            if let Some(name) = tok.strip_prefix("msg/").and_then(|t| t.strip_suffix(".msg")) {
                listed.push(name.to_string());
            }
        }
    }
    listed.sort();
    let present: Vec<String> = msg_files().into_iter().map(|(n, _)| n).collect();
    let mut errors = Vec::new();
    for p in &present {
        if !listed.contains(p) {
            errors.push(format!("{p}: msg/{p}.msg is not listed in CMakeLists.txt"));
        }
    }
    for l in &listed {
        if !present.contains(l) {
            errors.push(format!("{l}: CMakeLists.txt lists msg/{l}.msg, which does not exist"));
        }
    }
    report(&errors);
}

// ---- the checker itself: it must see real mismatches ----------------------------------------

const SAMPLE: &str = "\
# a comment line
std_msgs/msg/Header header  # trailing comment
uint64 seq
uint8 MODE_A=0   # comment after a constant
uint8 MODE_B = 0x1
float64 x        # m
string name
";

fn sample_info(
    fields: &'static [(&'static str, &'static str)],
    constants: &'static [(&'static str, &'static str, &'static str)],
) -> MessageInfo {
    MessageInfo {
        package: PACKAGE,
        name: "Sample",
        type_name: "ahc_msgs/msg/Sample",
        dds_type_name: "ahc_msgs::msg::dds_::Sample_",
        fields,
        constants,
    }
}

const GOOD_FIELDS: &[(&str, &str)] =
    &[("header", "std_msgs/Header"), ("seq", "uint64"), ("x", "float64"), ("name", "string")];
const GOOD_CONSTS: &[(&str, &str, &str)] = &[("MODE_A", "uint8", "0"), ("MODE_B", "uint8", "1")];

#[test]
fn parser_reads_fields_constants_and_comments() {
    let def = parse_msg(SAMPLE).unwrap();
    let fields: Vec<_> = def.fields.iter().map(|f| (f.name.as_str(), f.ros_type.as_str())).collect();
    assert_eq!(fields, GOOD_FIELDS);
    let consts: Vec<_> =
        def.constants.iter().map(|c| (c.name.as_str(), c.ros_type.as_str(), c.value.as_str())).collect();
    assert_eq!(consts, &[("MODE_A", "uint8", "0"), ("MODE_B", "uint8", "0x1")]);
    assert_eq!(normalize_type("Header"), "std_msgs/Header");
    assert_eq!(normalize_type("float64[3]"), "float64[3]");
    assert_eq!(normalize_type("HeaveState[]"), "ahc_msgs/HeaveState[]");
    assert_eq!(normalize_type("string<=8"), "string<=8");
    assert!(parse_msg("float64 BadName").is_err());
    assert!(parse_msg("uint8 lower=1").is_err());
}

#[test]
fn checker_accepts_the_matching_sample() {
    let def = parse_msg(SAMPLE).unwrap();
    assert_eq!(compare("Sample", &def, &sample_info(GOOD_FIELDS, GOOD_CONSTS)), Vec::<String>::new());
}

#[test]
fn checker_names_message_and_field_of_each_mismatch() {
    let def = parse_msg(SAMPLE).unwrap();
    let expect = |fields, consts, needle: &str| {
        let errors = compare("Sample", &def, &sample_info(fields, consts));
        assert!(
            errors.iter().any(|e| e.starts_with("Sample: ") && e.contains(needle)),
            "expected an error containing {needle:?}, got {errors:#?}"
        );
    };
    // Swapped order.
    expect(
        &[("header", "std_msgs/Header"), ("seq", "uint64"), ("name", "string"), ("x", "float64")],
        GOOD_CONSTS,
        "float64 x",
    );
    // Wrong type.
    expect(
        &[("header", "std_msgs/Header"), ("seq", "uint32"), ("x", "float64"), ("name", "string")],
        GOOD_CONSTS,
        "`seq` has type `uint64`",
    );
    // Renamed field.
    expect(
        &[("header", "std_msgs/Header"), ("seq", "uint64"), ("xx", "float64"), ("name", "string")],
        GOOD_CONSTS,
        "Rust has no field `x`",
    );
    // Missing and extra field.
    expect(&[("header", "std_msgs/Header"), ("seq", "uint64"), ("x", "float64")], GOOD_CONSTS, "`string name`");
    expect(
        &[("header", "std_msgs/Header"), ("seq", "uint64"), ("x", "float64"), ("name", "string"), ("extra", "bool")],
        GOOD_CONSTS,
        "`extra: bool`",
    );
    // Constants: wrong value, missing, extra, wrong type.
    expect(GOOD_FIELDS, &[("MODE_A", "uint8", "0"), ("MODE_B", "uint8", "2")], "`MODE_B` is `0x1`");
    expect(GOOD_FIELDS, &[("MODE_A", "uint8", "0")], "`uint8 MODE_B=0x1` (msg/Sample.msg:5) is missing in Rust");
    expect(
        GOOD_FIELDS,
        &[("MODE_A", "uint8", "0"), ("MODE_B", "uint8", "1"), ("MODE_C", "uint8", "2")],
        "Rust constant `MODE_C: uint8 = 2` is not in",
    );
    expect(GOOD_FIELDS, &[("MODE_A", "int8", "0"), ("MODE_B", "uint8", "1")], "`MODE_A` has type");
}

#[test]
fn checker_sees_missing_structs_and_missing_files() {
    let files = vec![("Sample".to_string(), SAMPLE.to_string())];
    let errors = check_all(&files, &[]);
    assert!(errors.iter().any(|e| e.contains("Sample: msg/Sample.msg has no Rust struct")), "{errors:#?}");
    let errors = check_all(&[], &[sample_info(GOOD_FIELDS, GOOD_CONSTS)]);
    assert!(errors.iter().any(|e| e.contains("Sample: Rust struct has no msg/Sample.msg")), "{errors:#?}");
    let with_default = "std_msgs/Header header\nuint64 seq 3\n";
    let errors = compare("Sample", &parse_msg(with_default).unwrap(), &sample_info(&GOOD_FIELDS[..2], &[]));
    assert!(errors.iter().any(|e| e.contains("default value `3`")), "{errors:#?}");
}
