//! What the benches share: where criterion wrote this run's estimates, and their medians.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// Where criterion writes its estimates, found as criterion finds it: `CRITERION_HOME`, else
/// `$CARGO_TARGET_DIR/criterion`, else the target directory `cargo metadata` reports.
pub fn criterion_dir() -> PathBuf {
    if let Some(home) = std::env::var_os("CRITERION_HOME") {
        return home.into();
    }
    if let Some(target) = std::env::var_os("CARGO_TARGET_DIR") {
        return PathBuf::from(target).join("criterion");
    }
    let metadata = std::env::var_os("CARGO").and_then(|cargo| {
        std::process::Command::new(cargo)
            .args(["metadata", "--format-version", "1", "--no-deps"])
            .output()
            .ok()
    });
    let target = metadata.and_then(|out| {
        let text = String::from_utf8(out.stdout).ok()?;
        json_string_after(&text, "\"target_directory\":").map(PathBuf::from)
    });
    target.unwrap_or_else(|| PathBuf::from("target")).join("criterion")
}

/// The string value following `key` in a JSON text (no escapes expected in a Unix path).
fn json_string_after(text: &str, key: &str) -> Option<String> {
    let rest = text[text.find(key)? + key.len()..].trim_start().strip_prefix('"')?;
    Some(rest[..rest.find('"')?].to_owned())
}

/// The median point estimate (ns per iteration) criterion wrote for `group/id`, if it was written
/// after `since`, i.e. by this run. A few lines of string search instead of a JSON dependency: the
/// file is criterion's `{"mean":{..},"median":{"confidence_interval":{..},"point_estimate":x,..},..}`.
pub fn median_ns(dir: &Path, group: &str, id: &str, since: SystemTime) -> Option<f64> {
    let path = dir.join(group).join(id).join("new").join("estimates.json");
    if std::fs::metadata(&path).ok()?.modified().ok()? < since {
        return None;
    }
    let text = std::fs::read_to_string(&path).ok()?;
    let median = &text[text.find("\"median\":")?..];
    let key = "\"point_estimate\":";
    let value = &median[median.find(key)? + key.len()..];
    value[..value.find([',', '}'])?].trim().parse().ok()
}
