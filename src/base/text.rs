//! Numbers in messages, in short form: a line that names a value stays a line, whatever the
//! value (`1e300`, not three hundred digits).

/// `x` with at most 8 significant digits: plain decimals for ordinary magnitudes (`0.1`, `52.5`,
/// `1000`, `0.00025`), scientific form otherwise (`1e300`, `1.5e-7`); `NaN`, `inf` and `-inf` as
/// such.
pub fn short(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    // Rounded to 8 significant digits: `d.ddddddde<exp>`.
    let sci = format!("{x:.7e}");
    let (mantissa, exponent) = sci.split_once('e').unwrap_or((sci.as_str(), "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    if (-4..9).contains(&exponent) {
        // The rounded value's shortest form has at most the 8 digits it was rounded to.
        let rounded: f64 = sci.parse().unwrap_or(x);
        return format!("{rounded}");
    }
    let mantissa = if mantissa.contains('.') {
        mantissa.trim_end_matches('0').trim_end_matches('.')
    } else {
        mantissa
    };
    format!("{mantissa}e{exponent}")
}

/// `x` with `decimals` decimals where that is short (magnitudes below 10⁹), else as [`short`].
pub fn fixed(x: f64, decimals: usize) -> String {
    if x.is_finite() && x.abs() < 1e9 {
        format!("{x:.decimals$}")
    } else {
        short(x)
    }
}

/// `s` as one CSV field: as it is, or in double quotes (inner quotes doubled) if it holds a
/// comma, a quote or a line break.
pub fn csv_field(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
    }
}

/// The fields of one CSV line, quoted fields unquoted ([`csv_field`]'s inverse); `None` if a
/// quote is left open.
pub fn split_csv(line: &str) -> Option<Vec<String>> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => fields.push(std::mem::take(&mut field)),
            (_, c) => field.push(c),
        }
    }
    (!quoted).then(|| {
        fields.push(field);
        fields
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordinary_numbers_are_plain_and_others_scientific() {
        for (x, want) in [
            (0.1, "0.1"),
            (52.5, "52.5"),
            (1000.0, "1000"),
            (1e6, "1000000"),
            (-2.25, "-2.25"),
            (0.00025, "0.00025"),
            (0.0, "0"),
            (1e300, "1e300"),
            (1.5e-7, "1.5e-7"),
            (-3.0e12, "-3e12"),
            (std::f64::consts::PI, "3.1415927"),
            (1.0 / 3.0 * 1e20, "3.3333333e19"),
            (f64::INFINITY, "inf"),
            (f64::NAN, "NaN"),
            (f64::MAX, "1.7976931e308"),
            (f64::MIN_POSITIVE, "2.2250739e-308"),
        ] {
            assert_eq!(short(x), want, "{x:e}");
        }
        assert_eq!(fixed(1414.2135, 3), "1414.214");
        assert_eq!(fixed(1e300, 3), "1e300");
    }

    #[test]
    fn csv_fields_round_trip_through_quotes() {
        let fields = ["plain", "a,b", "say \"hi\"", "", "x\ny"];
        let line: Vec<String> = fields.iter().map(|f| csv_field(f).into_owned()).collect();
        let line = line.join(",");
        assert_eq!(line, "plain,\"a,b\",\"say \"\"hi\"\"\",,\"x\ny\"");
        assert_eq!(split_csv(&line), Some(fields.map(String::from).to_vec()));
        assert_eq!(split_csv("a,\"open"), None);
    }
}
