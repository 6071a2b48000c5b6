//! How the report writes a relative change, a p-value and a claim's verdict, once for every
//! table and section.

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

/// A claim's verdict, in bold.
pub fn word(holds: bool) -> &'static str {
    if holds {
        "**holds**"
    } else {
        "**does not hold**"
    }
}
