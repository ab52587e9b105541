//! Axis lists as the CLI takes them: comma-separated numbers and `start:stop:step` ranges,
//! e.g. `1:20:1`, `5,10,20,30,45,60,75,90`, `-1e5,-5e4,0,5e4,1e5`.

/// Why an axis list was refused (the list or item as given, for the message).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AxisError {
    #[error("`{item}` in `{list}` is not a number")]
    NotANumber { item: String, list: String },
    #[error("range `{0}` must be start:stop:step")]
    RangeForm(String),
    #[error("range `{0}`: need start <= stop and a positive step")]
    RangeBounds(String),
    #[error("range `{0}` has more than {MAX_RANGE_VALUES} values")]
    RangeTooLong(String),
    #[error("axis `{0}` is empty")]
    Empty(String),
}

/// Most values one `start:stop:step` range may expand to.
pub const MAX_RANGE_VALUES: usize = 100_000;

/// Parse an axis list; ranges include `stop` when it lies on the step (to 1e-9 of a step).
pub fn parse_axis(s: &str) -> Result<Vec<f64>, AxisError> {
    let mut out = Vec::new();
    for item in s.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        let num = |t: &str| {
            t.trim().parse::<f64>().map_err(|_| AxisError::NotANumber { item: t.to_string(), list: s.to_string() })
        };
        if let Some((a, rest)) = item.split_once(':') {
            let (b, step) = rest.split_once(':').ok_or_else(|| AxisError::RangeForm(item.to_string()))?;
            let (a, b, step) = (num(a)?, num(b)?, num(step)?);
            if !(step.is_finite() && step > 0.0 && a.is_finite() && b.is_finite() && b >= a) {
                return Err(AxisError::RangeBounds(item.to_string()));
            }
            let n = ((b - a) / step + 1e-9).floor() as usize;
            if n > MAX_RANGE_VALUES {
                return Err(AxisError::RangeTooLong(item.to_string()));
            }
            out.extend((0..=n).map(|i| a + i as f64 * step));
        } else {
            out.push(num(item)?);
        }
    }
    if out.is_empty() {
        return Err(AxisError::Empty(s.to_string()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::{parse_axis, AxisError};

    #[test]
    fn lists_and_ranges() {
        assert_eq!(parse_axis("1:5:1").unwrap(), vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(parse_axis("5, 10,20").unwrap(), vec![5.0, 10.0, 20.0]);
        assert_eq!(parse_axis("-1e5,0,1e5").unwrap(), vec![-1e5, 0.0, 1e5]);
        assert_eq!(parse_axis("0:1:0.25,2").unwrap(), vec![0.0, 0.25, 0.5, 0.75, 1.0, 2.0]);
        assert_eq!(parse_axis("1:0:1"), Err(AxisError::RangeBounds("1:0:1".into())));
        assert_eq!(parse_axis("1,a"), Err(AxisError::NotANumber { item: "a".into(), list: "1,a".into() }));
        assert_eq!(parse_axis(" , "), Err(AxisError::Empty(" , ".into())));
        assert_eq!(parse_axis("1:2"), Err(AxisError::RangeForm("1:2".into())));
        assert_eq!(parse_axis("0:1:1e-6"), Err(AxisError::RangeTooLong("0:1:1e-6".into())));
        assert_eq!(parse_axis("1,a").unwrap_err().to_string(), "`a` in `1,a` is not a number");
    }
}
