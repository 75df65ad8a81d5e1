//! One settings file shared by several owners, errors at their lines.
//!
//! One settings file, several owners: a [`SettingsReader`] hands each crate (or the
//! application) the entries it knows, reports a bad value with file, line and field, and
//! at the end reports what no owner took; [`write_settings`] saves the owners' entries and
//! keeps the file's others.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

/// A settings file's TOML while its owners read it. Each owner takes its entries
/// ([`SettingsReader::take`], [`SettingsReader::take_bindings`]); [`SettingsReader::finish`]
/// reports every entry that none of them took.
#[derive(Debug)]
pub struct SettingsReader<'a> {
    path: &'a Path,
    text: &'a str,
    table: toml::Table,
    errors: Vec<SettingsError>,
    /// Tables whose entries several owners take one by one (`keys`, `buttons`), with the
    /// word for an entry none of them knows.
    shared: Vec<(&'static str, &'static str)>,
}

impl<'a> SettingsReader<'a> {
    /// The entries of settings `text` (`path` names it in errors). A syntax error is
    /// reported at its line and leaves nothing to take.
    pub fn new(path: &'a Path, text: &'a str) -> Self {
        let mut errors = Vec::new();
        let table = text.parse::<toml::Table>().unwrap_or_else(|error| {
            let line = toml_error_line(text, &error);
            errors.push(SettingsError::new(path, line, "", error.message().into()));
            toml::Table::new()
        });
        Self {
            path,
            text,
            table,
            errors,
            shared: Vec::new(),
        }
    }

    /// Takes the top-level entry `key`, if the file has it; no one else sees it then.
    pub fn take(&mut self, key: &str) -> Option<toml::Value> {
        self.table.remove(key)
    }

    /// Takes the top-level entry `key` into `into`; a value of the wrong kind is reported
    /// and `into` keeps its value. Whether a value was read.
    pub fn take_into<T: DeserializeOwned>(&mut self, key: &str, into: &mut T) -> bool {
        match self.take(key) {
            Some(value) => self.read(None, key, &value, into),
            None => false,
        }
    }

    /// Reads `value` (entry `key` of `section`, top level for `None`) into `into`; a value
    /// of the wrong kind is reported and `into` keeps its value. Whether it was read.
    pub fn read<T: DeserializeOwned>(
        &mut self,
        section: Option<&str>,
        key: &str,
        value: &toml::Value,
        into: &mut T,
    ) -> bool {
        match value.clone().try_into::<T>() {
            Ok(parsed) => {
                *into = parsed;
                true
            }
            Err(error) => {
                self.report(section, key, error.message().to_string());
                false
            }
        }
    }

    /// Reports entry `key` of `section` (top level for `None`) at its line.
    pub fn report(&mut self, section: Option<&str>, key: &str, message: String) {
        let line = settings_line(self.text, section, key);
        let field = section.map_or(key.to_string(), |s| format!("{s}.{key}"));
        self.errors
            .push(SettingsError::new(self.path, line, &field, message));
    }

    /// Takes the entries of the table `section` (`action = [inputs]`) whose name is an
    /// action `A`: each good list replaces `into`'s, a bad one is reported and keeps the
    /// default. Entries of other owners' actions stay for them; an entry no owner takes is
    /// reported by [`SettingsReader::finish`] as an unknown action.
    pub fn take_bindings<A: DeserializeOwned + Ord, T: DeserializeOwned>(
        &mut self,
        section: &'static str,
        into: &mut BTreeMap<A, Vec<T>>,
    ) {
        if !self.shared.iter().any(|(name, _)| *name == section) {
            self.shared.push((section, "unknown action"));
        }
        let Some(entries) = self.table.get_mut(section) else {
            return;
        };
        let Some(entries) = entries.as_table_mut() else {
            self.table.remove(section);
            self.report(None, section, "must be a table of action = [inputs]".into());
            return;
        };
        let ours: Vec<(A, String, toml::Value)> = entries
            .iter()
            .filter_map(|(name, inputs)| {
                let action = toml::Value::String(name.clone()).try_into::<A>().ok()?;
                Some((action, name.clone(), inputs.clone()))
            })
            .collect();
        for (_, name, _) in &ours {
            entries.remove(name);
        }
        for (action, name, inputs) in ours {
            let mut parsed: Vec<T> = Vec::new();
            self.read(Some(section), &name, &inputs, &mut parsed);
            if !parsed.is_empty() || inputs.as_array().is_some_and(|a| a.is_empty()) {
                into.insert(action, parsed);
            }
        }
    }

    /// The problems found, in the order of their lines, with every entry no owner took
    /// reported as unknown.
    pub fn finish(mut self) -> Vec<SettingsError> {
        let left = std::mem::take(&mut self.table);
        for (key, value) in &left {
            let shared = self.shared.iter().find(|(name, _)| name == key);
            match (shared, value.as_table()) {
                (Some(&(section, word)), Some(entries)) => {
                    for name in entries.keys() {
                        self.report(Some(section), name, word.into());
                    }
                }
                _ => self.report(None, key, "unknown setting".into()),
            }
        }
        self.errors.sort_by_key(|error| error.line);
        self.errors
    }
}

/// Parses settings `text` (`path` names it in errors) with `read` (each owner's part),
/// then reports what no owner took.
pub fn parse_settings<S>(
    path: &Path,
    text: &str,
    read: impl FnOnce(&mut SettingsReader) -> S,
) -> (S, Vec<SettingsError>) {
    let mut reader = SettingsReader::new(path, text);
    let settings = read(&mut reader);
    (settings, reader.finish())
}

/// Reads the settings file at `path` with `read` (each owner's part); a missing or
/// unreadable file gives `read`'s defaults and one error naming the file.
pub fn load_settings<S>(
    path: &Path,
    read: impl FnOnce(&mut SettingsReader) -> S,
) -> (S, Vec<SettingsError>) {
    let (text, unreadable) = match std::fs::read_to_string(path) {
        Ok(text) => (text, None),
        Err(error) => (
            String::new(),
            Some(SettingsError::new(
                path,
                0,
                "",
                format!("cannot read: {error}"),
            )),
        ),
    };
    let (settings, mut errors) = parse_settings(path, &text, read);
    errors.extend(unreadable);
    (settings, errors)
}

/// Adds `other`'s entries to `into`; a table both have (`keys`, `buttons`) gets the
/// entries of both.
pub fn merge_settings(into: &mut toml::Table, other: toml::Table) {
    for (key, value) in other {
        match (into.get_mut(&key), value) {
            (Some(toml::Value::Table(mine)), toml::Value::Table(theirs)) => mine.extend(theirs),
            (_, value) => {
                into.insert(key, value);
            }
        }
    }
}

/// Writes the settings `table` to `path` atomically. The file's entries the table does
/// not have (another owner's section, such as the study protocol's `[study]`) are kept.
pub fn write_settings(path: &Path, table: &toml::Table) -> Result<(), adof_data::FileError> {
    let mut all = std::fs::read_to_string(path)
        .ok()
        .and_then(|text| text.parse::<toml::Table>().ok())
        .unwrap_or_default();
    all.retain(|key, _| !table.contains_key(key));
    all.extend(table.clone());
    let text = toml::to_string_pretty(&all)
        .map_err(|error| adof_data::FileError::unwritable(path, error))?;
    adof_data::files::write_atomically(path, text.as_bytes())
}

/// The 1-based line where `key` is set (inside the table `section` if given), 0 if not
/// found, from the spans of toml's own parse: tables written as `[section]`, as dotted keys
/// (`section.key = ...`) or inline (`section = { key = ... }`) are all found.
pub fn settings_line(text: &str, section: Option<&str>, key: &str) -> usize {
    let Ok(document) = toml::de::DeTable::parse(text) else {
        return 0;
    };
    let top = document.get_ref();
    let table = match section {
        None => Some(top),
        Some(name) => top.get(name).and_then(|value| value.get_ref().as_table()),
    };
    table
        .and_then(|table| table.get_key_value(key))
        .map_or(0, |(key, _)| line_at(text, key.span().start))
}

/// The 1-based line a TOML parse `error` in `text` points at, 0 if it has no place.
pub fn toml_error_line(text: &str, error: &toml::de::Error) -> usize {
    error.span().map_or(0, |span| line_at(text, span.start))
}

/// The 1-based line of byte `offset` in `text`.
fn line_at(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// A settings entry that could not be used.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingsError {
    /// The settings file.
    pub file: PathBuf,
    /// 1-based line, 0 if unknown.
    pub line: usize,
    /// The field, e.g. `keys.dof1_plus`; empty for the whole file.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl SettingsError {
    fn new(file: &Path, line: usize, field: &str, message: String) -> Self {
        Self {
            file: file.to_path_buf(),
            line,
            field: field.to_string(),
            message,
        }
    }
}

impl fmt::Display for SettingsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if self.line > 0 {
            write!(f, ":{}", self.line)?;
        }
        if !self.field.is_empty() {
            write!(f, ", {}", self.field)?;
        }
        write!(f, ": {} (default kept)", self.message.trim())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
    #[serde(rename_all = "snake_case")]
    enum FirstOwners {
        Mine,
    }

    #[derive(serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
    #[serde(rename_all = "snake_case")]
    enum SecondOwners {
        Theirs,
    }

    /// Two owners share one file: each takes its own entries and its own actions of the
    /// shared `[keys]` table; what neither takes is reported once, in the order of lines.
    #[test]
    fn owners_take_their_entries_and_the_rest_is_reported() {
        let text =
            "beta = 2\nalpha = 1\n\n[keys]\nmine = [\"a\"]\ntheirs = [\"b\"]\nnobodys = [\"c\"]\n";
        let mut reader = SettingsReader::new(Path::new("two.toml"), text);
        let mut alpha = 0_i64;
        let mut first: BTreeMap<FirstOwners, Vec<String>> = BTreeMap::new();
        let mut second: BTreeMap<SecondOwners, Vec<String>> = BTreeMap::new();
        assert!(reader.take_into("alpha", &mut alpha));
        reader.take_bindings("keys", &mut first);
        reader.take_bindings("keys", &mut second);
        assert_eq!(alpha, 1);
        assert_eq!(first[&FirstOwners::Mine], ["a"]);
        assert_eq!(second[&SecondOwners::Theirs], ["b"]);
        let errors: Vec<String> = reader.finish().iter().map(ToString::to_string).collect();
        assert_eq!(
            errors,
            [
                "two.toml:1, beta: unknown setting (default kept)",
                "two.toml:7, keys.nobodys: unknown action (default kept)",
            ]
        );
    }

    #[test]
    fn a_wrong_kind_keeps_the_value_and_names_the_line() {
        let text = "# comment\nalpha = \"one\"\n";
        let mut reader = SettingsReader::new(Path::new("kind.toml"), text);
        let mut alpha = 7_i64;
        assert!(!reader.take_into("alpha", &mut alpha));
        assert_eq!(alpha, 7);
        let errors = reader.finish();
        assert_eq!((errors[0].line, errors[0].field.as_str()), (2, "alpha"));
    }

    #[test]
    fn merged_tables_keep_both_owners_entries() {
        let mut into: toml::Table = "a = 1\n[keys]\nx = 1\n".parse().unwrap();
        merge_settings(&mut into, "b = 2\n[keys]\ny = 2\n".parse().unwrap());
        let keys = into["keys"].as_table().unwrap();
        assert_eq!((keys.len(), into.len()), (2, 3));
    }
}
