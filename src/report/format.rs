//! How the report's tables write a relative change and a p-value, once for every table.

/// A relative change as a signed percentage, `+1.23%`.
pub fn pct(x: f64) -> String {
    format!("{:+.2}%", 100.0 * x)
}

/// A paired test's p-value, `<0.0001` below 1e-4, `–` where there is none.
pub fn p_text(p: Option<f64>) -> String {
    match p {
        None => "–".into(),
        Some(p) if p < 1e-4 => "<0.0001".into(),
        Some(p) => format!("{p:.4}"),
    }
}
