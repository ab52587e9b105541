//! Axis lists as the CLI takes them: comma-separated numbers and `start:stop:step` ranges,
//! e.g. `1:20:1`, `5,10,20,30,45,60,75,90`, `-1e5,-5e4,0,5e4,1e5`.

/// Parse an axis list; ranges include `stop` when it lies on the step (to 1e-9 of a step).
pub fn parse_axis(s: &str) -> Result<Vec<f64>, String> {
    let mut out = Vec::new();
    for item in s.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        let num = |t: &str| t.trim().parse::<f64>().map_err(|_| format!("`{t}` in `{s}` is not a number"));
        if let Some((a, rest)) = item.split_once(':') {
            let (b, step) = rest.split_once(':').ok_or_else(|| format!("range `{item}` must be start:stop:step"))?;
            let (a, b, step) = (num(a)?, num(b)?, num(step)?);
            if !(step.is_finite() && step > 0.0 && a.is_finite() && b.is_finite() && b >= a) {
                return Err(format!("range `{item}`: need start <= stop and a positive step"));
            }
            let n = ((b - a) / step + 1e-9).floor() as usize;
            if n > 100_000 {
                return Err(format!("range `{item}` has more than 100000 values"));
            }
            out.extend((0..=n).map(|i| a + i as f64 * step));
        } else {
            out.push(num(item)?);
        }
    }
    if out.is_empty() {
        return Err(format!("axis `{s}` is empty"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::parse_axis;

    #[test]
    fn lists_and_ranges() {
        assert_eq!(parse_axis("1:5:1").unwrap(), vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(parse_axis("5, 10,20").unwrap(), vec![5.0, 10.0, 20.0]);
        assert_eq!(parse_axis("-1e5,0,1e5").unwrap(), vec![-1e5, 0.0, 1e5]);
        assert_eq!(parse_axis("0:1:0.25,2").unwrap(), vec![0.0, 0.25, 0.5, 0.75, 1.0, 2.0]);
        assert!(
            parse_axis("1:0:1").is_err()
                && parse_axis("a").is_err()
                && parse_axis("").is_err()
                && parse_axis("1:2").is_err()
        );
    }
}
