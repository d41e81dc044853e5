//! Numbers as the report's sentences write them: ordinals, centimetre pairs
//! with the decimals that tell them apart, signed percentages, ranges and
//! lists.

pub(super) fn ordinal(rank: usize) -> String {
    let suffix = match (rank % 10, rank % 100) {
        (1, 11) | (2, 12) | (3, 13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{rank}{suffix}")
}

/// Two lengths in cm with as few decimals (two to four) as tell them apart.
pub(super) fn cm_pair(a: f64, b: f64) -> (String, String) {
    let digits = (2..=4)
        .find(|&digits| format!("{a:.digits$}") != format!("{b:.digits$}"))
        .unwrap_or(4);
    (format!("{a:.digits$}"), format!("{b:.digits$}"))
}

/// "+3%", "−0.4%" (one decimal below 10%), never "-0%".
pub(super) fn signed_percent(value: f64) -> String {
    if value.abs() < 10.0 {
        format!("{:+.1}%", (value * 10.0).round() / 10.0 + 0.0)
    } else {
        format!("{value:+.0}%")
    }
}

pub(super) fn percent_range(low: f64, high: f64) -> String {
    if low.round() == high.round() {
        format!("{low:.0}%")
    } else {
        format!("{low:.0}–{high:.0}%")
    }
}

pub(super) fn number_list(numbers: impl Iterator<Item = usize>) -> Option<String> {
    let texts: Vec<String> = numbers.map(|n| n.to_string()).collect();
    (!texts.is_empty()).then(|| texts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::{cm_pair, ordinal, signed_percent};

    #[test]
    fn ordinals_read_as_english() {
        let words: Vec<String> = [1, 2, 3, 4, 11, 12, 13, 21, 22, 101].map(ordinal).into();
        assert_eq!(
            words,
            [
                "1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "101st"
            ]
        );
    }

    #[test]
    fn centimetres_get_the_decimals_that_tell_them_apart() {
        assert_eq!(cm_pair(2.641, 2.72), ("2.64".into(), "2.72".into()));
        assert_eq!(cm_pair(2.6412, 2.6438), ("2.641".into(), "2.644".into()));
        assert_eq!(cm_pair(1.0, 1.0), ("1.0000".into(), "1.0000".into()));
    }

    #[test]
    fn percentages_carry_a_sign_and_never_read_minus_zero() {
        assert_eq!(signed_percent(-0.04), "+0.0%");
        assert_eq!(signed_percent(-5.64), "-5.6%");
        assert_eq!(signed_percent(3.0), "+3.0%");
        assert_eq!(signed_percent(-23.4), "-23%");
    }
}
