//! Mean and standard error over trials, and how the tables print them.

/// The mean and the standard error of the mean of `xs`, summed sequentially in the given order
/// (trial order), so the result is the same bytes on every run.
///
/// The standard error is `sqrt(Σ(x − x̄)² / ((n − 1)·n))`, i.e. the sample standard deviation
/// (n − 1 denominator) divided by √n; it is 0 when n = 1. When all values are equal (bitwise as
/// floats), the result is exactly that value and 0, free of rounding noise. `None` when `xs` is
/// empty.
pub fn mean_stderr(xs: &[f64]) -> Option<(f64, f64)> {
    let n = xs.len();
    let first = *xs.first()?;
    if xs.iter().all(|&x| x == first) {
        return Some((first, 0.0));
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    let ss: f64 = xs.iter().map(|x| (x - mean) * (x - mean)).sum();
    let stderr = (ss / ((n - 1) as f64 * n as f64)).sqrt();
    Some((mean, stderr))
}

/// A mean ± its standard error as the tables print it, one decimal each.
pub(crate) fn pm(mean: f64, stderr: f64) -> String {
    format!("{mean:.1} ± {stderr:.1}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_is_none() {
        assert_eq!(mean_stderr(&[]), None);
    }

    #[test]
    fn one_value_has_zero_stderr() {
        assert_eq!(mean_stderr(&[2.5]), Some((2.5, 0.0)));
    }

    #[test]
    fn uses_the_n_minus_1_denominator() {
        // 2, 5, 5: mean 4, Σ(x − x̄)² = 4 + 1 + 1 = 6, s² = 6 / 2 = 3, stderr = √(3 / 3) = 1.
        assert_eq!(mean_stderr(&[2.0, 5.0, 5.0]), Some((4.0, 1.0)));
        // 1, 2, 3: s² = 1, stderr = 1/√3.
        let (m, se) = mean_stderr(&[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(m, 2.0);
        assert!((se - 1.0 / 3f64.sqrt()).abs() < 1e-15);
        // Two values 0 and 2: s² = 2, stderr = √(2/2) = 1 (a population formula would give 0.5·√2).
        assert_eq!(mean_stderr(&[0.0, 2.0]), Some((1.0, 1.0)));
    }

    #[test]
    fn equal_values_give_that_value_and_zero_stderr() {
        assert_eq!(mean_stderr(&[0.25, 0.25, 0.25, 0.25]), Some((0.25, 0.0)));
        // Summing ten copies of 100/6 and dividing by 10 would not give 100/6 back exactly.
        let x = 100.0 / 6.0;
        assert_ne!([x; 10].iter().sum::<f64>() / 10.0, x);
        assert_eq!(mean_stderr(&[x; 10]), Some((x, 0.0)));
    }
}
