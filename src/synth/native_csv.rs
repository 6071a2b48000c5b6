//! The native CSV writer: `campaign.csv`, one row per segment, in hrc's own tabular format.
//!
//! Header `video,worker,label,start_s,end_s,units`; seconds are written exactly, as decimals with
//! three places, because every time is a whole number of milliseconds.

use std::path::Path;

use super::generate::Campaign;
use super::SynthError;

/// Milliseconds as exact decimal seconds with three places, e.g. `12345` → `12.345`.
pub fn seconds_3dp(ms: i64) -> String {
    let sign = if ms < 0 { "-" } else { "" };
    let abs = ms.unsigned_abs();
    format!("{sign}{}.{:03}", abs / 1000, abs % 1000)
}

/// Quotes a CSV field when it holds a comma, quote or line break (RFC 4180).
pub fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The text of `campaign.csv`.
pub fn native_csv(campaign: &Campaign) -> String {
    let mut out = String::from("video,worker,label,start_s,end_s,units\n");
    for s in &campaign.segments {
        let row = [
            csv_field(&s.video),
            csv_field(&s.worker),
            csv_field(&s.label),
            seconds_3dp(s.start_ms),
            seconds_3dp(s.end_ms),
            s.units.to_string(),
        ];
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// Writes the native CSV of every segment to `path`.
pub fn write_native_csv(campaign: &Campaign, path: &Path) -> Result<(), SynthError> {
    std::fs::write(path, native_csv(campaign)).map_err(|e| SynthError::write(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_are_exact() {
        for (ms, s) in [
            (0, "0.000"),
            (5, "0.005"),
            (12_345, "12.345"),
            (60_000, "60.000"),
            (-1_500, "-1.500"),
        ] {
            assert_eq!(seconds_3dp(ms), s);
        }
    }

    #[test]
    fn fields_are_quoted_only_when_needed() {
        assert_eq!(csv_field("tie corner"), "tie corner");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
    }
}
