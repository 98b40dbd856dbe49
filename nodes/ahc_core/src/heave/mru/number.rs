//! Strict number fields: plain decimals only. `str::parse::<f64>` would also
//! take `inf`, `NaN` and `1e9`, which no MRU sends and which must not pass.

/// `[+-]digits[.digits]` or `[+-].digits`, at most 20 characters.
pub(crate) fn decimal(field: &[u8]) -> Option<f64> {
    if field.is_empty() || field.len() > 20 {
        return None;
    }
    let body = match field[0] {
        b'+' | b'-' => &field[1..],
        _ => field,
    };
    let mut digits = 0;
    let mut dots = 0;
    for &c in body {
        match c {
            b'0'..=b'9' => digits += 1,
            b'.' => dots += 1,
            _ => return None,
        }
    }
    if digits == 0 || dots > 1 {
        return None;
    }
    std::str::from_utf8(field).ok()?.parse().ok()
}

/// Exactly `field.len()` ASCII digits as an integer.
pub(crate) fn digits(field: &[u8]) -> Option<u32> {
    if field.is_empty() || field.len() > 9 || !field.iter().all(u8::is_ascii_digit) {
        return None;
    }
    Some(field.iter().fold(0, |n, &c| n * 10 + u32::from(c - b'0')))
}

/// Exactly `field.len()` hexadecimal digits (either case).
pub(crate) fn hex(field: &[u8]) -> Option<u32> {
    if field.is_empty() || field.len() > 8 {
        return None;
    }
    field.iter().try_fold(0u32, |n, &c| Some(n * 16 + (c as char).to_digit(16)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_plain_decimals_pass() {
        assert_eq!(decimal(b"0.13"), Some(0.13));
        assert_eq!(decimal(b"-0.97"), Some(-0.97));
        assert_eq!(decimal(b"+2"), Some(2.0));
        assert_eq!(decimal(b".5"), Some(0.5));
        for bad in [&b""[..], b"-", b".", b"1.2.3", b"inf", b"NaN", b"1e3", b" 1", b"0x10", b"--1"] {
            assert_eq!(decimal(bad), None, "{:?}", std::str::from_utf8(bad));
        }
        assert_eq!(digits(b"0429"), Some(429));
        assert_eq!(digits(b"04 9"), None);
        assert_eq!(hex(b"4770"), Some(0x4770));
        assert_eq!(hex(b"fFcA"), Some(0xffca));
        assert_eq!(hex(b"4G70"), None);
    }
}
