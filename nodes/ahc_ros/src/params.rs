//! Declared parameters: specs, start-up layering, and the rules for changes.
//!
//! Values are `ahc_core::params::ParamValue` in a `ParamMap` (dotted names).
//! At start-up the declared defaults are overlaid, in this order, by each
//! `--params-file` (in command-line order; sections for this node as
//! `ahc_core::params::node_parameters` selects them) and then each `-p`
//! override that targets this node (in order). Each value is type-checked
//! with `ahc_core::params::coerce` (an integer may stand for a double) and
//! range-checked; the node's validator then sees the whole map.
//!
//! A name the node does not declare is an error in a `-p` override (a typo on
//! the command line). In a parameter file it is ignored with a warning, as
//! rclcpp ignores overrides of undeclared parameters, so one file (`/**`) can
//! serve several nodes; [`crate::NodeBuilder::strict_param_files`] makes it an
//! error instead.
//!
//! A set request (the `SetParameters` services or [`crate::Node::set_params`])
//! is refused if a name is undeclared, read-only, of the wrong type or out of
//! range, or if the validator rejects the resulting map; the reason goes back
//! to the caller.

use crate::args::RosArgs;
use ahc_core::params::{coerce, node_parameters, ParamError, ParamMap, ParamValue};
use ros2_client::parameters::raw;
use std::collections::BTreeMap;
use std::path::Path;

/// The parameter every node declares.
pub const USE_SIM_TIME: &str = "use_sim_time";

/// The node's check of a candidate parameter map (all its declared
/// parameters, without the built-in `use_sim_time`).
pub type Validator = dyn Fn(&ParamMap) -> Result<(), String> + Send + Sync;

/// A numeric range (`rcl_interfaces/msg/IntegerRange`, `FloatingPointRange`).
/// Bounds are inclusive; `step` 0 means any value in the range; otherwise a
/// value must be `from + n * step` (or `to`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    Integer { from: i64, to: i64, step: u64 },
    Double { from: f64, to: f64, step: f64 },
}

impl Range {
    pub fn integer(from: i64, to: i64) -> Range {
        Range::Integer { from, to, step: 0 }
    }

    pub fn double(from: f64, to: f64) -> Range {
        Range::Double { from, to, step: 0.0 }
    }

    /// `Ok` or why `value` is outside the range (e.g. `outside its range 1..=2000`).
    pub fn check(&self, value: &ParamValue) -> Result<(), String> {
        match (self, value) {
            (Range::Integer { from, to, step }, ParamValue::Integer(v)) => {
                let on_step = *step == 0 || *v == *to || (v - from).rem_euclid(*step as i64) == 0;
                if v < from || v > to || !on_step {
                    return Err(format!("outside its range {from}..={to}{}", step_text(*step as f64)));
                }
                Ok(())
            }
            (Range::Double { from, to, step }, ParamValue::Double(v)) => {
                let tol = 1e-9 * from.abs().max(to.abs()).max(1.0);
                let inside = *v >= from - tol && *v <= to + tol;
                let on_step = *step == 0.0 || (v - to).abs() <= tol || {
                    let n = (v - from) / step;
                    (n - n.round()).abs() * step <= tol
                };
                if !inside || !on_step || v.is_nan() {
                    return Err(format!("outside its range {from:?}..={to:?}{}", step_text(*step)));
                }
                Ok(())
            }
            _ => Err(format!("a {} range does not fit a {} value", self.kind(), value.type_name())),
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            Range::Integer { .. } => "integer",
            Range::Double { .. } => "double",
        }
    }
}

fn step_text(step: f64) -> String {
    if step == 0.0 {
        String::new()
    } else {
        format!(" in steps of {step}")
    }
}

/// One declared parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Dotted name, e.g. `payload.mass`.
    pub name: String,
    /// Default value; fixes the type.
    pub default: ParamValue,
    pub description: String,
    /// Plain-language constraints beyond the range (`describe` shows them).
    pub constraints: String,
    /// Settable at start-up (files, `-p`) but not afterwards.
    pub read_only: bool,
    pub range: Option<Range>,
}

impl ParamSpec {
    pub fn new(name: impl Into<String>, default: ParamValue) -> ParamSpec {
        ParamSpec {
            name: name.into(),
            default,
            description: String::new(),
            constraints: String::new(),
            read_only: false,
            range: None,
        }
    }

    pub fn description(mut self, text: impl Into<String>) -> ParamSpec {
        self.description = text.into();
        self
    }

    pub fn constraints(mut self, text: impl Into<String>) -> ParamSpec {
        self.constraints = text.into();
        self
    }

    pub fn read_only(mut self) -> ParamSpec {
        self.read_only = true;
        self
    }

    pub fn range(mut self, range: Range) -> ParamSpec {
        self.range = Some(range);
        self
    }

    /// One spec per entry of a declared map (e.g. `Configuration::declared()`).
    pub fn from_map(map: &ParamMap) -> Vec<ParamSpec> {
        map.iter().map(|(k, v)| ParamSpec::new(k.clone(), v.clone())).collect()
    }
}

/// Parameters of one node: specs and current values (with `use_sim_time`).
#[derive(Debug)]
pub(crate) struct ParamTable {
    specs: BTreeMap<String, ParamSpec>,
    defaults: ParamMap,
    values: ParamMap,
    /// `use_sim_time` was added by us, not declared by the node.
    builtin_sim_time: bool,
}

/// An accepted change: the new values, and the names set.
#[derive(Debug)]
pub(crate) struct Accepted {
    pub values: ParamMap,
    pub changed: Vec<(String, ParamValue)>,
}

impl ParamTable {
    pub fn new(specs: Vec<ParamSpec>) -> Result<ParamTable, String> {
        let mut map = BTreeMap::new();
        let mut builtin_sim_time = true;
        for spec in specs {
            if spec.name.is_empty() {
                return Err("a parameter name must not be empty".into());
            }
            if spec.name == USE_SIM_TIME {
                if !matches!(spec.default, ParamValue::Bool(_)) {
                    return Err("`use_sim_time` must be a bool".into());
                }
                builtin_sim_time = false;
            }
            if let Some(r) = &spec.range {
                r.check(&spec.default)
                    .map_err(|e| format!("parameter `{}` default {}: {e}", spec.name, spec.default))?;
            }
            if map.contains_key(&spec.name) {
                return Err(format!("parameter `{}` is declared twice", spec.name));
            }
            map.insert(spec.name.clone(), spec);
        }
        if builtin_sim_time {
            map.insert(
                USE_SIM_TIME.into(),
                ParamSpec::new(USE_SIM_TIME, ParamValue::Bool(false))
                    .description("Follow /clock (rosgraph_msgs/msg/Clock) instead of the system clock."),
            );
        }
        let defaults: ParamMap = map.iter().map(|(k, s)| (k.clone(), s.default.clone())).collect();
        Ok(ParamTable { specs: map, values: defaults.clone(), defaults, builtin_sim_time })
    }

    /// Applies the start-up layers; returns warnings (ignored names).
    pub fn apply_overrides(
        &mut self,
        args: &RosArgs,
        node_name: &str,
        fqn: &str,
        read_file: impl Fn(&Path) -> std::io::Result<String>,
        strict_files: bool,
        declared_elsewhere: &dyn Fn(&str) -> bool,
    ) -> Result<Vec<String>, crate::Error> {
        let mut warnings = Vec::new();
        for path in &args.params_files {
            let text = read_file(path).map_err(|source| crate::Error::ParamFile { path: path.clone(), source })?;
            let source = path.display().to_string();
            let layer = node_parameters(&text, &source, fqn)?;
            for (name, value) in &layer {
                if !self.specs.contains_key(name) && declared_elsewhere(name) {
                    continue;
                }
                if !self.specs.contains_key(name) && !strict_files {
                    warnings.push(format!("parameter file {source}: `{name}` is not a parameter of {fqn}; ignored"));
                    continue;
                }
                self.set_startup(&source, name, value)?;
            }
        }
        for p in args.params.iter().filter(|p| p.applies_to(node_name, fqn)) {
            // A `-p` given to a whole system may be another node's parameter.
            if !self.specs.contains_key(&p.name) && declared_elsewhere(&p.name) {
                continue;
            }
            self.set_startup("-p", &p.name, &p.value)?;
        }
        Ok(warnings)
    }

    fn set_startup(&mut self, source: &str, name: &str, value: &ParamValue) -> Result<(), crate::Error> {
        let v = coerce(&self.defaults, source, name, value)?;
        if let Some(r) = &self.specs[name].range {
            r.check(&v).map_err(|reason| ParamError::invalid(name, &v, format!("{reason} (from {source})")))?;
        }
        self.values.insert(name.to_string(), v);
        Ok(())
    }

    /// All values, `use_sim_time` included.
    pub fn values(&self) -> &ParamMap {
        &self.values
    }

    /// What the node sees: its own parameters (without a built-in `use_sim_time`).
    pub fn node_view(&self, values: &ParamMap) -> ParamMap {
        let mut m = values.clone();
        if self.builtin_sim_time {
            m.remove(USE_SIM_TIME);
        }
        m
    }

    pub fn use_sim_time(&self) -> bool {
        matches!(self.values.get(USE_SIM_TIME), Some(ParamValue::Bool(true)))
    }

    /// Checks a set of changes; on success returns the new values.
    pub fn try_set(
        &self,
        changes: &[(String, ros2_client::ParameterValue)],
        validator: Option<&Validator>,
    ) -> Result<Accepted, String> {
        let mut candidate = self.values.clone();
        let mut changed = Vec::new();
        for (name, value) in changes {
            let Some(spec) = self.specs.get(name) else {
                return Err(format!("parameter `{name}` is not declared by this node"));
            };
            if spec.read_only {
                return Err(format!("parameter `{name}` is read-only"));
            }
            let value = from_ros_value(value).map_err(|e| format!("parameter `{name}`: {e}"))?;
            let value = coerce(&self.defaults, "set request", name, &value).map_err(|e| e.to_string())?;
            if let Some(r) = &spec.range {
                r.check(&value).map_err(|reason| format!("parameter `{name}` = {value}: {reason}"))?;
            }
            candidate.insert(name.clone(), value.clone());
            changed.push((name.clone(), value));
        }
        if let Some(v) = validator {
            v(&self.node_view(&candidate))?;
        }
        Ok(Accepted { values: candidate, changed })
    }

    pub fn commit(&mut self, values: ParamMap) {
        self.values = values;
    }

    /// `rcl_interfaces/srv/GetParameters`: `NOT_SET` for unknown names.
    pub fn get(&self, names: &[String]) -> Vec<raw::ParameterValue> {
        names
            .iter()
            .map(|n| match self.values.get(n) {
                Some(v) => to_raw(v),
                None => ros2_client::ParameterValue::NotSet.into(),
            })
            .collect()
    }

    /// `rcl_interfaces/srv/GetParameterTypes`.
    pub fn types(&self, names: &[String]) -> Vec<u8> {
        self.get(names).iter().map(|v| v.ptype).collect()
    }

    /// `rcl_interfaces/srv/ListParameters`, as rclcpp answers it: with no
    /// prefixes, names with fewer than `depth` dots (0: all); otherwise names
    /// equal to a prefix or under `prefix.` within `depth` more levels.
    pub fn list(&self, prefixes: &[String], depth: u64) -> ros2_client::rcl_interfaces::ListParametersResult {
        let within = |s: &str| depth == 0 || (s.matches('.').count() as u64) < depth;
        let mut names = Vec::new();
        let mut found_prefixes: Vec<String> = Vec::new();
        for name in self.values.keys() {
            let all = prefixes.is_empty() && within(name);
            let matched = prefixes.iter().any(|p| {
                name == p || name.strip_prefix(p.as_str()).is_some_and(|rest| rest.starts_with('.') && within(rest))
            });
            if all || matched {
                names.push(name.clone());
                if let Some((ns, _)) = name.rsplit_once('.') {
                    if !found_prefixes.iter().any(|p| p == ns) {
                        found_prefixes.push(ns.to_string());
                    }
                }
            }
        }
        ros2_client::rcl_interfaces::ListParametersResult { names, prefixes: found_prefixes }
    }

    /// `rcl_interfaces/srv/DescribeParameters`; unknown names get type `NOT_SET`.
    pub fn describe(&self, names: &[String]) -> Vec<raw::ParameterDescriptor> {
        names
            .iter()
            .map(|n| match self.specs.get(n) {
                Some(spec) => descriptor(spec),
                None => raw::ParameterDescriptor {
                    name: n.clone(),
                    r#type: raw::ParameterType::NOT_SET,
                    description: String::new(),
                    additional_constraints: String::new(),
                    read_only: false,
                    dynamic_typing: false,
                    floating_point_range: vec![],
                    integer_range: vec![],
                },
            })
            .collect()
    }
}

fn descriptor(spec: &ParamSpec) -> raw::ParameterDescriptor {
    let (floating_point_range, integer_range) = match spec.range {
        None => (vec![], vec![]),
        Some(Range::Double { from, to, step }) => {
            (vec![raw::FloatingPointRange { from_value: from, to_value: to, step }], vec![])
        }
        Some(Range::Integer { from, to, step }) => {
            (vec![], vec![raw::IntegerRange { from_value: from, to_value: to, step: step as i64 }])
        }
    };
    raw::ParameterDescriptor {
        name: spec.name.clone(),
        r#type: to_raw(&spec.default).ptype,
        description: spec.description.clone(),
        additional_constraints: spec.constraints.clone(),
        read_only: spec.read_only,
        dynamic_typing: false,
        floating_point_range,
        integer_range,
    }
}

/// ahc_core's value as ros2-client's.
pub fn to_ros_value(v: &ParamValue) -> ros2_client::ParameterValue {
    use ros2_client::ParameterValue as R;
    match v.clone() {
        ParamValue::Bool(b) => R::Boolean(b),
        ParamValue::Integer(i) => R::Integer(i),
        ParamValue::Double(d) => R::Double(d),
        ParamValue::String(s) => R::String(s),
        ParamValue::BoolArray(a) => R::BooleanArray(a),
        ParamValue::IntegerArray(a) => R::IntegerArray(a),
        ParamValue::DoubleArray(a) => R::DoubleArray(a),
        ParamValue::StringArray(a) => R::StringArray(a),
    }
}

/// ros2-client's value as ahc_core's; byte arrays and `NOT_SET` have no counterpart.
pub fn from_ros_value(v: &ros2_client::ParameterValue) -> Result<ParamValue, String> {
    use ros2_client::ParameterValue as R;
    Ok(match v.clone() {
        R::Boolean(b) => ParamValue::Bool(b),
        R::Integer(i) => ParamValue::Integer(i),
        R::Double(d) => ParamValue::Double(d),
        R::String(s) => ParamValue::String(s),
        R::BooleanArray(a) => ParamValue::BoolArray(a),
        R::IntegerArray(a) => ParamValue::IntegerArray(a),
        R::DoubleArray(a) => ParamValue::DoubleArray(a),
        R::StringArray(a) => ParamValue::StringArray(a),
        R::ByteArray(_) => return Err("byte arrays are not supported".into()),
        R::NotSet => return Err("a declared parameter cannot be unset".into()),
    })
}

pub(crate) fn to_raw(v: &ParamValue) -> raw::ParameterValue {
    to_ros_value(v).into()
}

/// `-p node:name:=value` targets: a bare node name (any namespace, as
/// `ahc_core` treats bare names in files), a fully qualified name, or an rcl
/// wildcard pattern (`*` one token, `**` any number).
#[cfg(test)]
mod tests {
    use super::*;
    use ros2_client::ParameterValue as R;
    use std::collections::HashMap;

    fn specs() -> Vec<ParamSpec> {
        vec![
            ParamSpec::new("rate_hz", ParamValue::Integer(100)).description("Loop rate").range(Range::integer(1, 2000)),
            ParamSpec::new("gain", ParamValue::Double(0.5)).range(Range::Double { from: 0.0, to: 2.0, step: 0.25 }),
            ParamSpec::new("payload.mass", ParamValue::Double(500.0)),
            ParamSpec::new("payload.layers", ParamValue::Integer(3)),
            ParamSpec::new("heave.kind", ParamValue::String("sine".into())),
            ParamSpec::new("model", ParamValue::String("rig".into())).read_only(),
        ]
    }

    fn args(a: &[&str]) -> RosArgs {
        let mut v = vec!["prog", "--ros-args"];
        v.extend_from_slice(a);
        RosArgs::parse(v).unwrap().0
    }

    fn files(pairs: &[(&str, &str)]) -> impl Fn(&Path) -> std::io::Result<String> {
        let map: HashMap<String, String> = pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        move |p: &Path| {
            map.get(p.to_str().unwrap())
                .cloned()
                .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"))
        }
    }

    const A: &str = "/**:\n  ros__parameters:\n    rate_hz: 200\n    payload: {mass: 300}\n    other_node_param: 1\n";
    const B: &str = "/x/demo:\n  ros__parameters:\n    rate_hz: 400\n    model: test_rig\n";

    #[test]
    fn use_sim_time_is_always_declared() {
        let t = ParamTable::new(specs()).unwrap();
        assert_eq!(t.values()[USE_SIM_TIME], ParamValue::Bool(false));
        assert!(!t.node_view(t.values()).contains_key(USE_SIM_TIME));
        let own = ParamTable::new(vec![ParamSpec::new(USE_SIM_TIME, ParamValue::Bool(true))]).unwrap();
        assert!(own.use_sim_time());
        assert!(own.node_view(own.values()).contains_key(USE_SIM_TIME));
        assert!(ParamTable::new(vec![ParamSpec::new(USE_SIM_TIME, ParamValue::Integer(1))]).is_err());
    }

    #[test]
    fn bad_declarations_are_refused() {
        let dup = vec![ParamSpec::new("a", ParamValue::Integer(1)), ParamSpec::new("a", ParamValue::Integer(2))];
        assert!(ParamTable::new(dup).unwrap_err().contains("twice"));
        let out = vec![ParamSpec::new("a", ParamValue::Integer(0)).range(Range::integer(1, 2))];
        assert!(ParamTable::new(out).unwrap_err().contains("range"));
        let kind = vec![ParamSpec::new("a", ParamValue::Integer(1)).range(Range::double(0.0, 2.0))];
        assert!(ParamTable::new(kind).is_err());
    }

    #[test]
    fn files_then_overrides_layer_in_order() {
        let mut t = ParamTable::new(specs()).unwrap();
        let a = args(&[
            "-p",
            "gain:=1",
            "--params-file",
            "a.yaml",
            "--params-file",
            "b.yaml",
            "-p",
            "payload.layers:=2",
            "-p",
            "other:rate_hz:=7",
            "-p",
            "demo:heave.kind:=spectrum",
            "-p",
            "use_sim_time:=true",
        ]);
        let warnings = t
            .apply_overrides(&a, "demo", "/x/demo", files(&[("a.yaml", A), ("b.yaml", B)]), false, &|_| false)
            .unwrap();
        let v = t.values();
        assert_eq!(v["rate_hz"], ParamValue::Integer(400), "later file wins");
        assert_eq!(v["payload.mass"], ParamValue::Double(300.0), "integer widened to double");
        assert_eq!(v["payload.layers"], ParamValue::Integer(2));
        assert_eq!(v["gain"], ParamValue::Double(1.0), "-p applies after the files");
        assert_eq!(v["heave.kind"], ParamValue::String("spectrum".into()));
        assert_eq!(v["model"], ParamValue::String("test_rig".into()), "read-only is settable at start-up");
        assert!(t.use_sim_time());
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].contains("other_node_param"), "{warnings:?}");
    }

    #[test]
    fn start_up_errors_name_the_source() {
        let run = |a: &[&str], strict: bool| {
            let mut t = ParamTable::new(specs()).unwrap();
            t.apply_overrides(
                &args(a),
                "demo",
                "/x/demo",
                files(&[("a.yaml", A), ("bad.yaml", "/**: [")]),
                strict,
                &|_| false,
            )
            .unwrap_err()
            .to_string()
        };
        let e = run(&["-p", "rate_hz:=fast"], false);
        assert!(e.contains("rate_hz") && e.contains("integer") && e.contains("-p"), "{e}");
        let e = run(&["-p", "rate_hz:=5000"], false);
        assert!(e.contains("1..=2000") && e.contains("-p"), "{e}");
        let e = run(&["-p", "payload.mas:=1.0"], false);
        assert!(e.contains("payload.mass"), "suggests the declared name: {e}");
        let e = run(&["--params-file", "a.yaml"], true);
        assert!(e.contains("other_node_param") && e.contains("a.yaml"), "{e}");
        let e = run(&["--params-file", "bad.yaml"], false);
        assert!(e.contains("bad.yaml"), "{e}");
        let e = run(&["--params-file", "missing.yaml"], false);
        assert!(e.contains("missing.yaml"), "{e}");
    }

    #[test]
    fn node_targets() {
        let targets = |t: &str| {
            crate::ParamOverride { node: Some(t.into()), name: "x".into(), value: ParamValue::Bool(true) }
                .applies_to("demo", "/x/demo")
        };
        assert!(targets("demo"));
        assert!(targets("/x/demo"));
        assert!(!targets("/demo"));
        assert!(targets("/**"));
        assert!(targets("/x/*"));
        assert!(!targets("/y/*"));
    }

    #[test]
    fn set_rules() {
        let t = ParamTable::new(specs()).unwrap();
        let set = |n: &str, v: R| t.try_set(&[(n.to_string(), v)], None).map(|a| a.values);
        assert_eq!(set("rate_hz", R::Integer(500)).unwrap()["rate_hz"], ParamValue::Integer(500));
        assert_eq!(set("payload.mass", R::Integer(200)).unwrap()["payload.mass"], ParamValue::Double(200.0));
        assert!(set("rate_hz", R::Integer(0)).unwrap_err().contains("range"));
        assert!(set("rate_hz", R::Double(5.0)).unwrap_err().contains("integer"));
        assert!(set("nope", R::Integer(1)).unwrap_err().contains("not declared"));
        assert!(set("model", R::String("x".into())).unwrap_err().contains("read-only"));
        assert!(set("gain", R::NotSet).is_err());
        assert!(set("gain", R::ByteArray(vec![1])).is_err());
        assert!(set("gain", R::Double(0.75)).is_ok());
        assert!(set("gain", R::Double(2.0)).is_ok());
        assert!(set("gain", R::Double(0.8)).unwrap_err().contains("steps of 0.25"));
        assert!(set("gain", R::Double(f64::NAN)).is_err());
        assert!(set(USE_SIM_TIME, R::Boolean(true)).is_ok());
        assert!(set(USE_SIM_TIME, R::Integer(1)).is_err());
    }

    #[test]
    fn validator_sees_the_whole_candidate_map() {
        let t = ParamTable::new(specs()).unwrap();
        let v: Box<Validator> = Box::new(|m: &ParamMap| {
            assert!(!m.contains_key(USE_SIM_TIME));
            match (&m["payload.mass"], &m["payload.layers"]) {
                (ParamValue::Double(mass), ParamValue::Integer(l)) if *mass > 100.0 * *l as f64 => Ok(()),
                _ => Err("payload.mass must exceed 100 kg per layer".into()),
            }
        });
        let changes = [("payload.layers".to_string(), R::Integer(10))];
        assert!(t.try_set(&changes, Some(&*v)).unwrap_err().contains("per layer"));
        let changes = [("payload.layers".to_string(), R::Integer(10)), ("payload.mass".to_string(), R::Double(2000.0))];
        let ok = t.try_set(&changes, Some(&*v)).unwrap();
        assert_eq!(ok.changed.len(), 2);
    }

    #[test]
    fn list_and_describe_like_rclcpp() {
        let t = ParamTable::new(specs()).unwrap();
        let l = t.list(&[], 0);
        assert_eq!(
            l.names,
            ["gain", "heave.kind", "model", "payload.layers", "payload.mass", "rate_hz", "use_sim_time"]
        );
        assert_eq!(l.prefixes, ["heave", "payload"]);
        assert_eq!(t.list(&[], 1).names, ["gain", "model", "rate_hz", "use_sim_time"]);
        assert_eq!(t.list(&["payload".into()], 0).names, ["payload.layers", "payload.mass"]);
        let d = t.describe(&["rate_hz".into(), "model".into(), "unknown".into()]);
        assert_eq!(d[0].description, "Loop rate");
        assert_eq!(d[0].r#type, raw::ParameterType::INTEGER);
        assert_eq!(d[0].integer_range[0].to_value, 2000);
        assert!(d[1].read_only);
        assert_eq!(d[2].r#type, raw::ParameterType::NOT_SET);
        let g = t.get(&["gain".into(), "unknown".into()]);
        assert_eq!(g[0].double_value, 0.5);
        assert_eq!(g[1].ptype, raw::ParameterType::NOT_SET);
        assert_eq!(t.types(&["heave.kind".into()]), [raw::ParameterType::STRING]);
    }
}
