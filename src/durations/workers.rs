//! The workers file (`annotations/workers.csv`: `worker,skill`), which gives each worker a skill level.

use std::collections::BTreeMap;
use std::path::Path;

use super::Error;
use crate::domain::Skill;

/// Reads a workers file into worker id → skill.
///
/// The header must name `worker` and `skill` (other columns are ignored); every row needs both,
/// a known skill level, and a worker id not seen before in the file.
pub fn read_workers(path: &Path) -> Result<BTreeMap<String, Skill>, Error> {
    let bytes = std::fs::read(path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            Error::MissingWorkers {
                path: path.to_path_buf(),
            }
        } else {
            Error::Read {
                path: path.to_path_buf(),
                source,
            }
        }
    })?;
    parse_workers(path, &bytes)
}

/// Parses the bytes of a workers file; `path` is used in messages.
pub fn parse_workers(path: &Path, bytes: &[u8]) -> Result<BTreeMap<String, Skill>, Error> {
    let bad = |line: u64, expected: &str, found: String| Error::Workers {
        path: path.to_path_buf(),
        line,
        expected: expected.to_string(),
        found,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(bytes);
    let header = reader
        .headers()
        .map_err(|e| bad(1, "a header `worker,skill`", e.to_string()))?
        .clone();
    let col = |name: &str| header.iter().position(|h| h.eq_ignore_ascii_case(name));
    let (Some(wc), Some(sc)) = (col("worker"), col("skill")) else {
        return Err(bad(
            1,
            "a header naming `worker` and `skill`",
            header.iter().collect::<Vec<_>>().join(","),
        ));
    };
    let mut workers = BTreeMap::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            bad(line, "a CSV row", e.to_string())
        })?;
        let line = record.position().map_or(0, |p| p.line());
        let worker = record.get(wc).unwrap_or("").to_string();
        let skill_text = record.get(sc).unwrap_or("");
        if worker.is_empty() {
            return Err(bad(line, "a worker id", "an empty field".into()));
        }
        let skill = Skill::parse(skill_text).ok_or_else(|| {
            bad(
                line,
                "a skill of apprentice, journeyman or expert",
                format!("`{skill_text}`"),
            )
        })?;
        if workers.insert(worker.clone(), skill).is_some() {
            return Err(bad(line, "each worker once", format!("`{worker}` again")));
        }
    }
    Ok(workers)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<BTreeMap<String, Skill>, Error> {
        parse_workers(Path::new("workers.csv"), text.as_bytes())
    }

    #[test]
    fn reads_workers_and_skills() {
        let w = parse("worker,skill\r\nW01, expert\nW02,Apprentice\n").unwrap();
        assert_eq!(w["W01"], Skill::Expert);
        assert_eq!(w["W02"], Skill::Apprentice);
    }

    #[test]
    fn errors_name_the_line() {
        let err = parse("worker,skill\nW01,expert\nW02,guru\n")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("workers.csv:3") && err.contains("guru"),
            "{err}"
        );
        let err = parse("worker,skill\nW01,expert\nW01,expert\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("again"), "{err}");
        let err = parse("id,level\n").unwrap_err().to_string();
        assert!(err.contains("workers.csv:1"), "{err}");
    }
}
