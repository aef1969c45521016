//! The input tree and its reader: Python dicts, JSON and TOML all arrive as
//! a [`Value`], and every parser in the core (scenarios, locate and observe
//! problems, readings) walks it with a [`Node`], which knows its dotted path
//! so that every error names the offending field (`finger.radius`,
//! `readings.t[3]`, `finger_motion[1].duration`).
//!
//! Numbers may be NaN or infinite in the tree so that the error can say so
//! and where.

use crate::{Error, Result, Vec2};
use std::collections::BTreeMap;

/// A loosely typed input tree (what JSON, TOML and Python dicts have in common).
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    List(Vec<Value>),
    Map(BTreeMap<String, Value>),
}

impl From<&serde_json::Value> for Value {
    fn from(v: &serde_json::Value) -> Self {
        match v {
            serde_json::Value::Null => Value::Null,
            serde_json::Value::Bool(b) => Value::Bool(*b),
            serde_json::Value::Number(n) => Value::Num(n.as_f64().unwrap_or(f64::NAN)),
            serde_json::Value::String(s) => Value::Str(s.clone()),
            serde_json::Value::Array(a) => Value::List(a.iter().map(Value::from).collect()),
            serde_json::Value::Object(m) => Value::Map(m.iter().map(|(k, v)| (k.clone(), Value::from(v))).collect()),
        }
    }
}

impl Value {
    /// What kind of value this is, for error messages ("a mapping").
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Null => "null",
            Value::Bool(_) => "a boolean",
            Value::Num(_) => "a number",
            Value::Str(_) => "a string",
            Value::List(_) => "a list",
            Value::Map(_) => "a mapping",
        }
    }

    /// Parses JSON text into a tree; a syntax error names `what`.
    pub fn from_json_str(text: &str, what: &str) -> Result<Value> {
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| Error::invalid(what, format!("not valid JSON: {e}")))?;
        Ok(Value::from(&v))
    }
}

/// A position in the input tree, with its dotted path for error messages.
/// The root's path is empty; errors about the root itself name it by the
/// document's name (`scenario`, `problem`).
#[derive(Clone, Debug)]
pub struct Node<'a> {
    v: &'a Value,
    path: String,
    root: &'static str,
}

impl<'a> Node<'a> {
    /// The root of a scenario.
    pub fn root(v: &'a Value) -> Self {
        Node::document(v, "scenario")
    }

    /// The root of a document called `name` in errors about the whole of it.
    pub fn document(v: &'a Value, name: &'static str) -> Self {
        Node { v, path: String::new(), root: name }
    }

    /// A value standing at `path` (for values that come from elsewhere, such
    /// as a keyword argument that overrides a field).
    pub fn at(v: &'a Value, path: impl Into<String>) -> Self {
        Node { v, path: path.into(), root: "scenario" }
    }

    /// The value here.
    pub fn value(&self) -> &'a Value {
        self.v
    }

    /// The dotted path of `key` below this node.
    pub fn path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_owned()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// The field this node names in errors.
    pub fn field(&self) -> &str {
        if self.path.is_empty() {
            self.root
        } else {
            &self.path
        }
    }

    /// An error about this field.
    pub fn error(&self, message: impl Into<String>) -> Error {
        Error::invalid(self.field(), message)
    }

    /// "must be {want}, got {kind}".
    pub fn type_error(&self, want: &str) -> Error {
        self.error(format!("must be {want}, got {}", self.v.kind()))
    }

    pub fn is_null(&self) -> bool {
        matches!(self.v, Value::Null)
    }

    /// Checks this is a mapping with only known keys.
    pub fn map_keys(&self, known: &[&str]) -> Result<Node<'a>> {
        let Value::Map(m) = self.v else { return Err(self.type_error("a mapping")) };
        for k in m.keys() {
            if !known.contains(&k.as_str()) {
                return Err(Error::invalid(
                    self.path(k),
                    format!("unknown field; expected one of {}", known.join(", ")),
                ));
            }
        }
        Ok(self.clone())
    }

    /// The keys of a mapping (none for anything else).
    pub fn keys(&self) -> Vec<&'a str> {
        match self.v {
            Value::Map(m) => m.keys().map(String::as_str).collect(),
            _ => Vec::new(),
        }
    }

    /// Whether a mapping has `key`, even if it is null.
    pub fn has(&self, key: &str) -> bool {
        matches!(self.v, Value::Map(m) if m.contains_key(key))
    }

    /// The entry `key` of a mapping; absent or null is `None`.
    pub fn opt(&self, key: &str) -> Option<Node<'a>> {
        match self.v {
            Value::Map(m) => m.get(key).filter(|v| !matches!(v, Value::Null)).map(|v| Node {
                v,
                path: self.path(key),
                root: self.root,
            }),
            _ => None,
        }
    }

    /// The entry `key` of a mapping, which must be there and not null.
    pub fn req(&self, key: &str) -> Result<Node<'a>> {
        self.opt(key).ok_or_else(|| Error::invalid(self.path(key), "is required"))
    }

    pub fn opt_num(&self, key: &str) -> Result<Option<f64>> {
        self.opt(key).map(|n| n.num()).transpose()
    }

    /// A finite number.
    pub fn num(&self) -> Result<f64> {
        match self.v {
            Value::Num(x) if x.is_finite() => Ok(*x),
            Value::Num(x) => Err(self.error(format!("must be a finite number, got {x}"))),
            _ => Err(self.type_error("a number")),
        }
    }

    /// A finite number > 0.
    pub fn positive(&self) -> Result<f64> {
        let x = self.num()?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.error(format!("must be > 0, got {x}")))
        }
    }

    /// A non-negative integer (below 1e9).
    pub fn index(&self) -> Result<usize> {
        let x = self.num()?;
        if x >= 0.0 && x.fract() == 0.0 && x < 1e9 {
            Ok(x as usize)
        } else {
            Err(self.error(format!("must be a non-negative integer, got {x}")))
        }
    }

    /// `true` or `false` (1 and 0 also do, as numpy and some files write them).
    pub fn bool(&self) -> Result<bool> {
        match self.v {
            Value::Bool(b) => Ok(*b),
            Value::Num(x) if *x == 0.0 || *x == 1.0 => Ok(*x == 1.0),
            other => Err(self.error(format!("must be true or false, got {}", other.kind()))),
        }
    }

    pub fn str(&self) -> Result<&'a str> {
        match self.v {
            Value::Str(s) => Ok(s),
            _ => Err(self.type_error("a string")),
        }
    }

    /// The items of a list, each named `field[i]`.
    pub fn list(&self) -> Result<Vec<Node<'a>>> {
        match self.v {
            Value::List(items) => Ok(items
                .iter()
                .enumerate()
                .map(|(i, v)| Node { v, path: format!("{}[{i}]", self.field()), root: self.root })
                .collect()),
            _ => Err(self.type_error("a list")),
        }
    }

    /// A list of finite numbers.
    pub fn nums(&self) -> Result<Vec<f64>> {
        if !matches!(self.v, Value::List(_)) {
            return Err(self.type_error("a list of numbers"));
        }
        self.list()?.iter().map(Node::num).collect()
    }

    pub fn vec2(&self) -> Result<Vec2> {
        let items = self.list()?;
        if items.len() != 2 {
            return Err(self.error(format!("must be a list of 2 numbers, got {} items", items.len())));
        }
        Ok(Vec2::new(items[0].num()?, items[1].num()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(text: &str) -> Value {
        Value::from_json_str(text, "test").unwrap()
    }

    #[test]
    fn errors_name_the_path() {
        let v = tree(r#"{"a": {"b": [1, "x", null]}, "n": null}"#);
        let root = Node::document(&v, "problem");
        assert_eq!(root.field(), "problem");
        let b = root.req("a").unwrap().req("b").unwrap();
        assert_eq!(b.field(), "a.b");
        let items = b.list().unwrap();
        assert_eq!(items[0].index().unwrap(), 1);
        assert_eq!(items[1].num().unwrap_err().to_string(), "a.b[1]: must be a number, got a string");
        assert!(b.nums().unwrap_err().to_string().starts_with("a.b[1]:"));
        assert!(root.opt("n").is_none() && root.has("n") && !root.has("m"));
        assert_eq!(root.req("n").unwrap_err().to_string(), "n: is required");
        assert!(root.map_keys(&["a"]).unwrap_err().to_string().starts_with("n: unknown field"));
        assert!(Node::at(&Value::Num(0.5), "x").index().is_err());
        assert!(Node::at(&Value::Num(1.0), "x").bool().unwrap());
        assert!(Node::at(&Value::Str("y".into()), "x").bool().is_err());
    }
}
