//! ROS 2 names: validation, expansion against the node, and remapping.
//!
//! As rcl does it (`rcl_expand_topic_name`, `rcl_remap_topic_name`):
//! 1. the name is validated as written (relative, absolute, `~`-private, or
//!    with `{node}` / `{ns}` / `{namespace}` substitutions);
//! 2. it is expanded to a fully qualified name: `/abs` stays, `rel` becomes
//!    `<namespace>/rel`, `~/p` becomes `<namespace>/<node>/p`;
//! 3. the first remap rule whose `from`, expanded the same way, equals it
//!    replaces it by the rule's `to`, also expanded. Rules may target one node
//!    (`node:from:=to`, matched against the node's final name).

use crate::args::{RemapFrom, RemapRule, RemapScope};

/// A name that breaks the ROS 2 naming rules.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("invalid ROS name `{name}`: {reason}")]
pub struct NameError {
    pub name: String,
    pub reason: String,
}

fn err(name: &str, reason: impl Into<String>) -> NameError {
    NameError { name: name.into(), reason: reason.into() }
}

/// A token between slashes: `[A-Za-z_][A-Za-z0-9_]*` with no `__`.
fn check_token(full: &str, tok: &str) -> Result<(), NameError> {
    if tok.is_empty() {
        return Err(err(full, "empty token (repeated or trailing `/`)"));
    }
    if let Some(c) = tok.chars().find(|c| !(c.is_ascii_alphanumeric() || *c == '_')) {
        return Err(err(full, format!("character `{c}` is not allowed")));
    }
    if tok.starts_with(|c: char| c.is_ascii_digit()) {
        return Err(err(full, format!("token `{tok}` starts with a digit")));
    }
    if tok.contains("__") {
        return Err(err(full, format!("token `{tok}` has a repeated underscore")));
    }
    Ok(())
}

/// A node name: one token.
pub fn validate_node_name(name: &str) -> Result<(), NameError> {
    if name.is_empty() {
        return Err(err(name, "a node name must not be empty"));
    }
    if name.contains('/') {
        return Err(err(name, "a node name has no `/` (use a namespace)"));
    }
    check_token(name, name)
}

/// A namespace: `/` or `/tok/tok`, absolute, no trailing slash.
pub fn validate_namespace(ns: &str) -> Result<(), NameError> {
    if ns == "/" {
        return Ok(());
    }
    let Some(rest) = ns.strip_prefix('/') else {
        return Err(err(ns, "a namespace must be absolute (start with `/`)"));
    };
    rest.split('/').try_for_each(|t| check_token(ns, t))
}

/// A topic or service name as written: relative, absolute, `~` or `~/...`,
/// with optional `{node}`, `{ns}`, `{namespace}` substitutions.
pub fn validate_topic_name(name: &str) -> Result<(), NameError> {
    if name.is_empty() {
        return Err(err(name, "a name must not be empty"));
    }
    if name.ends_with('/') {
        return Err(err(name, "a name must not end with `/`"));
    }
    let body = match name.strip_prefix('~') {
        Some("") => return Ok(()),
        Some(rest) => rest.strip_prefix('/').ok_or_else(|| err(name, "`~` must be followed by `/`"))?,
        None => name.strip_prefix('/').unwrap_or(name),
    };
    for tok in body.split('/') {
        // A token may be (or contain) balanced substitutions.
        let mut plain = String::new();
        let mut chars = tok.chars();
        while let Some(c) = chars.next() {
            match c {
                '{' => {
                    let sub: String = chars.by_ref().take_while(|&c| c != '}').collect();
                    if !["node", "ns", "namespace"].contains(&sub.as_str()) {
                        return Err(err(name, format!("unknown or unbalanced substitution `{{{sub}`")));
                    }
                    plain.push('s');
                }
                '}' => return Err(err(name, "unbalanced `}`")),
                '~' => return Err(err(name, "`~` is only allowed at the start")),
                c => plain.push(c),
            }
        }
        check_token(name, &plain)?;
    }
    Ok(())
}

/// A fully qualified name after expansion: absolute tokens.
pub fn validate_full_name(name: &str) -> Result<(), NameError> {
    let Some(rest) = name.strip_prefix('/') else {
        return Err(err(name, "a fully qualified name starts with `/`"));
    };
    rest.split('/').try_for_each(|t| check_token(name, t))
}

/// Resolves a node's topic and service names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NameResolver {
    node: String,
    namespace: String,
    rules: Vec<RemapRule>,
}

impl NameResolver {
    /// `node` and `namespace` are final (already `__node`/`__ns`-remapped);
    /// `remaps` are all rules from the command line (node and namespace rules
    /// and rules for other nodes are skipped).
    pub fn new(node: &str, namespace: &str, remaps: &[RemapRule]) -> Result<Self, NameError> {
        validate_node_name(node)?;
        validate_namespace(namespace)?;
        let rules: Vec<RemapRule> =
            remaps.iter().filter(|r| matches!(r.from, RemapFrom::Name(_)) && r.targets(node)).cloned().collect();
        let resolver = NameResolver { node: node.into(), namespace: namespace.into(), rules };
        for r in &resolver.rules {
            if let RemapFrom::Name(from) = &r.from {
                resolver.expand(from)?;
            }
            resolver.expand(&r.to)?;
        }
        Ok(resolver)
    }

    pub fn node_name(&self) -> &str {
        &self.node
    }

    pub fn namespace(&self) -> &str {
        &self.namespace
    }

    /// `/namespace/node`.
    pub fn fully_qualified_name(&self) -> String {
        join(&self.namespace, &self.node)
    }

    /// The node's logger name as rcl forms it: the fully qualified name
    /// without the leading `/`, with `.` for `/` (`/x/demo` logs as `x.demo`).
    pub fn logger_name(&self) -> String {
        self.fully_qualified_name().trim_start_matches('/').replace('/', ".")
    }

    /// Expands a name to its fully qualified form, without remapping.
    pub fn expand(&self, name: &str) -> Result<String, NameError> {
        validate_topic_name(name)?;
        let ns_sub = if self.namespace == "/" { "" } else { self.namespace.as_str() };
        let substituted = name.replace("{node}", &self.node).replace("{namespace}", ns_sub).replace("{ns}", ns_sub);
        let full = if let Some(rest) = substituted.strip_prefix('~') {
            format!("{}{rest}", self.fully_qualified_name())
        } else if substituted.starts_with('/') {
            substituted
        } else {
            join(&self.namespace, &substituted)
        };
        validate_full_name(&full).map_err(|e| err(name, format!("expands to `{full}`: {}", e.reason)))?;
        Ok(full)
    }

    /// The fully qualified, remapped name of a topic.
    pub fn resolve_topic(&self, name: &str) -> Result<String, NameError> {
        self.resolve(name, RemapScope::Topic)
    }

    /// The fully qualified, remapped name of a service.
    pub fn resolve_service(&self, name: &str) -> Result<String, NameError> {
        self.resolve(name, RemapScope::Service)
    }

    fn resolve(&self, name: &str, scope: RemapScope) -> Result<String, NameError> {
        let expanded = self.expand(name)?;
        for rule in &self.rules {
            if rule.scope != RemapScope::Any && rule.scope != scope {
                continue;
            }
            let RemapFrom::Name(from) = &rule.from else {
                continue;
            };
            if self.expand(from)? == expanded {
                return self.expand(&rule.to);
            }
        }
        Ok(expanded)
    }
}

fn join(namespace: &str, name: &str) -> String {
    if namespace == "/" {
        format!("/{name}")
    } else {
        format!("{namespace}/{name}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::args::RosArgs;

    fn resolver(node: &str, ns: &str, rules: &[&str]) -> NameResolver {
        let mut argv = vec!["p", "--ros-args"];
        for r in rules {
            argv.push("-r");
            argv.push(r);
        }
        let (ros, _) = RosArgs::parse(argv).unwrap();
        NameResolver::new(node, ns, &ros.remaps).unwrap()
    }

    #[test]
    fn relative_absolute_and_private_names() {
        let r = resolver("demo", "/x", &[]);
        assert_eq!(r.expand("heave").unwrap(), "/x/heave");
        assert_eq!(r.expand("a/b").unwrap(), "/x/a/b");
        assert_eq!(r.expand("/abs").unwrap(), "/abs");
        assert_eq!(r.expand("~").unwrap(), "/x/demo");
        assert_eq!(r.expand("~/state").unwrap(), "/x/demo/state");
        assert_eq!(r.expand("{node}/out").unwrap(), "/x/demo/out");
        assert_eq!(r.expand("{ns}/{node}").unwrap(), "/x/demo");
        assert_eq!(r.expand("{namespace}/t").unwrap(), "/x/t");
        assert_eq!(r.fully_qualified_name(), "/x/demo");
        assert_eq!(r.logger_name(), "x.demo");
    }

    #[test]
    fn root_and_nested_namespaces() {
        let r = resolver("n", "/", &[]);
        assert_eq!(r.expand("t").unwrap(), "/t");
        assert_eq!(r.expand("~/t").unwrap(), "/n/t");
        assert_eq!(r.expand("{ns}/t").unwrap(), "/t");
        assert_eq!(r.fully_qualified_name(), "/n");
        assert_eq!(r.logger_name(), "n");
        let r = resolver("n", "/a/b", &[]);
        assert_eq!(r.expand("t").unwrap(), "/a/b/t");
        assert_eq!(r.logger_name(), "a.b.n");
    }

    #[test]
    fn invalid_names_are_rejected_with_a_reason() {
        let r = resolver("demo", "/x", &[]);
        for bad in ["", "a//b", "a/", "9a", "a/9b", "~a", "a~", "a-b", "{bogus}", "{node", "a}", "a__b", "a b"] {
            let e = r.expand(bad).unwrap_err();
            assert!(!e.reason.is_empty(), "{bad}");
        }
        assert!(validate_namespace("x").is_err());
        assert!(validate_namespace("/x/").is_err());
        assert!(validate_namespace("/").is_ok());
        assert!(validate_node_name("a/b").is_err());
        assert!(validate_node_name("").is_err());
        assert!(validate_node_name("_ok1").is_ok());
        assert!(NameResolver::new("demo", "rel", &[]).is_err());
    }

    #[test]
    fn remaps_match_after_expansion_and_first_rule_wins() {
        let r = resolver("demo", "/x", &["heave:=/sea/heave", "/x/heave:=never", "~/cmd:=cmd_in"]);
        assert_eq!(r.resolve_topic("heave").unwrap(), "/sea/heave");
        // The rule `heave` is expanded against the node, so the absolute
        // spelling of the same topic is remapped too.
        assert_eq!(r.resolve_topic("/x/heave").unwrap(), "/sea/heave");
        assert_eq!(r.resolve_topic("~/cmd").unwrap(), "/x/cmd_in");
        assert_eq!(r.resolve_topic("/x/demo/cmd").unwrap(), "/x/cmd_in");
        assert_eq!(r.resolve_topic("other").unwrap(), "/x/other");
    }

    #[test]
    fn node_targeted_and_scoped_rules() {
        let rules = ["plant:out:=plant_out", "demo:out:=demo_out", "rosservice://out:=svc_out"];
        let r = resolver("demo", "/x", &rules);
        assert_eq!(r.resolve_topic("out").unwrap(), "/x/demo_out");
        let r = resolver("plant", "/x", &rules);
        assert_eq!(r.resolve_topic("out").unwrap(), "/x/plant_out");
        let r = resolver("other", "/x", &rules);
        assert_eq!(r.resolve_topic("out").unwrap(), "/x/out");
        assert_eq!(r.resolve_service("out").unwrap(), "/x/svc_out");
        let r = resolver("n", "/x", &["rostopic://t:=/tt"]);
        assert_eq!(r.resolve_topic("t").unwrap(), "/tt");
        assert_eq!(r.resolve_service("t").unwrap(), "/x/t");
    }

    #[test]
    fn namespace_and_node_remaps_feed_the_resolver() {
        let (ros, _) =
            RosArgs::parse(["p", "--ros-args", "-r", "__ns:=/x", "-r", "__node:=demo", "-r", "demo:~/a:=b"]).unwrap();
        let node = ros.node_name("orig");
        let ns = ros.namespace("orig", "/ahc");
        let r = NameResolver::new(node, ns, &ros.remaps).unwrap();
        assert_eq!(r.fully_qualified_name(), "/x/demo");
        assert_eq!(r.resolve_topic("~/a").unwrap(), "/x/b");
        assert_eq!(r.resolve_topic("value").unwrap(), "/x/value");
    }
}
