//! Numbers and quoted input in messages: short, whatever their size.

/// `v` with at most six significant digits, in scientific form outside 1e-3 … 1e6
/// (`1e30`, `2.5e-7`, `0.3`, `14.2`), so that an error never quotes a 300-digit number.
pub fn short(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    if (1e-3..1e6).contains(&a) {
        let decimals = (5 - libm::log10(a).floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.')
        } else {
            &s
        };
        s.to_string()
    } else {
        let s = format!("{v:.5e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        format!("{m}e{e}")
    }
}

/// At most `n` characters of `s`, with `…` when cut: how messages quote user input.
pub fn clip(s: &str, n: usize) -> String {
    match s.char_indices().nth(n) {
        Some((i, _)) => format!("{}…", s.get(..i).unwrap_or_default()),
        None => s.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::{clip, short};

    #[test]
    fn quoted_input_is_clipped() {
        assert_eq!(clip("abc", 5), "abc");
        assert_eq!(clip("ééééééé", 3), "ééé…");
    }

    #[test]
    fn numbers_are_short_at_any_size() {
        assert_eq!(short(1e300), "1e300");
        assert_eq!(short(-2.5e-7), "-2.5e-7");
        assert_eq!(short(0.1 + 0.2), "0.3");
        assert_eq!(short(14.2), "14.2");
        assert_eq!(short(25000.0), "25000");
        assert_eq!(short(123456789.0), "1.23457e8");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(f64::NAN), "NaN");
        assert_eq!(short(-f64::INFINITY), "-inf");
        assert!(short(-1.0e-300).len() < 12);
    }
}
