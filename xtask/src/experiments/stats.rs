//! The few statistics the experiment tables need: mean, sample standard
//! deviation, the Student-t 95 % confidence interval of a mean, median,
//! min–max, ratios of paired samples, and the Wilson 95 % interval of a
//! success rate.
//!
//! Written here rather than pulled in as a crate: it is fifty lines, and the
//! t quantile is computed from the t distribution itself (regularised
//! incomplete beta function, then bisection), so it is right for every
//! sample size, not only the ones a table lists. The tests check it against
//! published table values. (statrs 0.19's `StudentsT::inverse_cdf(0.975)` was
//! tried instead and kept out: it gives 1.8266 for df = 10⁷, where the
//! quantile is 1.95996, and fails the last assertion of
//! `t_quantiles_match_published_tables`.)

/// Mean, spread and range of one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Summary {
    /// Sample size.
    pub(crate) n: usize,
    /// Arithmetic mean.
    pub(crate) mean: f64,
    /// Sample standard deviation (divisor n − 1); `None` for n < 2.
    pub(crate) sd: Option<f64>,
    /// Half-width of the two-sided 95 % confidence interval of the mean
    /// (Student's t with n − 1 degrees of freedom); `None` for n < 2.
    pub(crate) ci95: Option<f64>,
    /// Median (mean of the two middle values for even n).
    pub(crate) median: f64,
    /// Smallest value.
    pub(crate) min: f64,
    /// Largest value.
    pub(crate) max: f64,
}

impl Summary {
    /// The summary of `xs`, or `None` when it is empty (a table then shows "—").
    pub(crate) fn of(xs: &[f64]) -> Option<Self> {
        let n = xs.len();
        if n == 0 {
            return None;
        }
        let mean = mean(xs);
        let sd = (n >= 2).then(|| sample_sd(xs, mean));
        let ci95 = sd.map(|sd| t_quantile(0.975, (n - 1) as f64) * sd / (n as f64).sqrt());
        let mut sorted = xs.to_vec();
        sorted.sort_by(f64::total_cmp);
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        Some(Self {
            n,
            mean,
            sd,
            ci95,
            median,
            min: sorted[0],
            max: sorted[n - 1],
        })
    }
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// Sample standard deviation (divisor n − 1); `xs.len()` ≥ 2.
fn sample_sd(xs: &[f64], mean: f64) -> f64 {
    let ss: f64 = xs.iter().map(|x| (x - mean) * (x - mean)).sum();
    (ss / (xs.len() - 1) as f64).sqrt()
}

/// Per-pair ratios a_i / b_i of paired samples (pairs with b_i = 0 skipped).
pub(crate) fn ratios(pairs: &[(f64, f64)]) -> Vec<f64> {
    pairs
        .iter()
        .filter(|(_, b)| *b != 0.0)
        .map(|(a, b)| a / b)
        .collect()
}

/// The Wilson score 95 % interval of a success rate, `k` successes in `n`
/// trials (Wilson 1927): unlike the normal approximation p ± 1.96 √(p(1−p)/n)
/// it stays inside [0, 1] and is not empty at 0 or n successes, which a
/// handful of seeds per team size often gives. `None` for n = 0.
pub(crate) fn wilson95(k: usize, n: usize) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    // The normal distribution's 0.975 quantile.
    const Z: f64 = 1.959_963_984_540_054;
    let (k, n) = (k.min(n) as f64, n as f64);
    let p = k / n;
    let z2 = Z * Z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // At 0 or n successes one end is exactly 0 or 1; say so rather than
    // leave it to rounding.
    let lo = if k == 0.0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    Some((lo, hi))
}

/// The p-quantile of Student's t distribution with `df` degrees of freedom
/// (0 < p < 1, df > 0), by bisection on the CDF to machine precision.
pub(crate) fn t_quantile(p: f64, df: f64) -> f64 {
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        return -t_quantile(1.0 - p, df);
    }
    // Bracket: the CDF is increasing; grow the upper end until it covers p.
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while t_cdf(hi, df) < p && hi < 1e12 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// CDF of Student's t: for t ≥ 0, 1 − ½ I_x(df/2, ½) with x = df / (df + t²).
fn t_cdf(t: f64, df: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(df / (df + t * t), 0.5 * df, 0.5);
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The regularised incomplete beta function I_x(a, b), by its continued
/// fraction (modified Lentz), using the symmetry I_x(a,b) = 1 − I_{1−x}(b,a)
/// where the fraction converges faster.
fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_fraction(x, a, b) / a
    } else {
        1.0 - ln_front.exp() * beta_fraction(1.0 - x, b, a) / b
    }
}

fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=500 {
        let m = f64::from(m);
        for num in [
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0)),
        ] {
            d = 1.0 + num * d;
            if d.abs() < TINY {
                d = TINY;
            }
            c = 1.0 + num / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            h *= d * c;
        }
        // The last factor applied was d * c: stop when it is 1 to precision.
        if (d * c - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, nine coefficients: ~15 digits).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut s = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        s += c / (x + i as f64);
    }
    let t = x + G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + s.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    /// Two-sided 95 % critical values t(0.975, df), as printed (to 9+
    /// digits) in standard tables, e.g. NIST/SEMATECH e-Handbook 1.3.6.7.2.
    #[test]
    fn t_quantiles_match_published_tables() {
        let table = [
            (1.0, 12.706_204_736),
            (2.0, 4.302_652_730),
            (3.0, 3.182_446_305),
            (4.0, 2.776_445_105),
            (9.0, 2.262_157_163),
            (24.0, 2.063_898_562),
            (30.0, 2.042_272_456),
            (100.0, 1.983_971_519),
        ];
        for (df, want) in table {
            let got = t_quantile(0.975, df);
            assert!(close(got, want, 1e-9), "df {df}: {got} vs {want}");
        }
        // Other quantiles and the symmetry.
        assert!(close(t_quantile(0.995, 10.0), 3.169_272_673, 1e-9));
        assert!(close(t_quantile(0.95, 5.0), 2.015_048_373, 1e-9));
        assert!(close(t_quantile(0.025, 4.0), -2.776_445_105, 1e-9));
        // Large df tends to the normal quantile 1.959964.
        assert!(close(t_quantile(0.975, 1e7), 1.959_963_985, 1e-6));
    }

    #[test]
    fn ln_gamma_known_values() {
        assert!(close(ln_gamma(1.0), 0.0, 1e-14));
        assert!(close(ln_gamma(0.5), 0.5 * std::f64::consts::PI.ln(), 1e-14));
        assert!(close(ln_gamma(10.0), 362_880.0_f64.ln(), 1e-14));
    }

    /// [1, 2, 3, 4, 5]: mean 3, s = √2.5, CI half-width t(0.975, 4) · √2.5 / √5
    /// = 2.776445105 · 0.707106781 = 1.963243 (by hand; scipy's
    /// `stats.t.interval(0.95, 4, loc=3, scale=sem)` gives (1.036757, 4.963243)).
    #[test]
    fn summary_of_small_sample() {
        let s = Summary::of(&[3.0, 1.0, 5.0, 2.0, 4.0]).expect("non-empty");
        assert_eq!(s.n, 5);
        assert!(close(s.mean, 3.0, 1e-15));
        assert!(close(s.ci95.expect("n ≥ 2"), 1.963_243_161, 1e-8));
        assert!(close(s.sd.expect("n ≥ 2"), 2.5_f64.sqrt(), 1e-15));
        assert_eq!((s.median, s.min, s.max), (3.0, 1.0, 5.0));

        // Even n: the median is the mean of the middle two. [2, 4, 4, 5]:
        // mean 3.75, s² = (3.0625 + 0.0625·2 + 1.5625)/3 = 1.583333,
        // half-width 3.182446305 · 1.258306 / 2 = 2.002245.
        let s = Summary::of(&[5.0, 4.0, 2.0, 4.0]).expect("non-empty");
        assert!(close(s.median, 4.0, 1e-15));
        assert!(close(s.mean, 3.75, 1e-15));
        assert!(close(s.ci95.expect("n ≥ 2"), 2.002_245_225, 1e-8));

        // One value: a mean, no interval; none: no summary.
        let s = Summary::of(&[7.0]).expect("non-empty");
        assert_eq!((s.mean, s.sd, s.ci95), (7.0, None, None));
        assert_eq!(Summary::of(&[]), None);
    }

    #[test]
    fn paired_ratios() {
        let r = ratios(&[(2.0, 4.0), (3.0, 4.0), (1.0, 0.0)]);
        assert_eq!(r, vec![0.5, 0.75]);
        let s = Summary::of(&r).expect("non-empty");
        // mean 0.625, s = 0.1767767, half-width 12.706204736 · 0.125 = 1.5882756.
        assert!(close(s.mean, 0.625, 1e-15));
        assert!(close(s.ci95.expect("n ≥ 2"), 1.588_275_592, 1e-8));
    }

    /// Wilson intervals against Newcombe (1998), *Two-sided confidence
    /// intervals for the single proportion*, Stat. Med. 17:857, Table I
    /// (method 3, the score interval; printed to 4 decimals), and 5 of 10 by
    /// hand: centre 0.5, half-width 1.96 · √(0.025 + 0.00960) / 1.38415 = 0.26341.
    #[test]
    fn wilson_intervals() {
        let published = [
            (81, 263, 0.2553, 0.3662),
            (15, 148, 0.0624, 0.1605),
            (0, 20, 0.0, 0.1611),
            (1, 29, 0.0061, 0.1718),
        ];
        for (k, n, lo, hi) in published {
            let (l, h) = wilson95(k, n).expect("n > 0");
            assert!(
                (l - lo).abs() < 5e-5 && (h - hi).abs() < 5e-5,
                "{k}/{n}: {l} {h}"
            );
        }
        let (l, h) = wilson95(5, 10).expect("n > 0");
        assert!(close(l, 0.5 - 0.263_406_9, 1e-6) && close(h, 0.5 + 0.263_406_9, 1e-6));
        // All or nothing: the interval touches the bound and is not empty.
        assert_eq!(wilson95(10, 10).map(|(_, h)| h), Some(1.0));
        assert!(wilson95(10, 10).is_some_and(|(l, _)| l > 0.7 && l < 0.73));
        assert_eq!(wilson95(0, 0), None);
    }
}
