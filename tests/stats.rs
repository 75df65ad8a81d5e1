//! The statistics behind the paired tests, against published values.
//!
//! The statistics behind `adof eval`'s paired tests: Student's t distribution and the
//! paired t-test against published values, small p-values kept to their digits, and the
//! t quantiles of the printed tables.

#[test]
fn t_distribution_and_paired_test_match_published_values() {
    use adof_eval::stats::{mean_interval_95, median, paired_t_test, t_cdf, t_quantile};
    // Table values of Student's t: 97.5 % quantiles for 1, 10 and 1000 degrees of freedom.
    for (df, quantile) in [(1.0, 12.706), (10.0, 2.228), (1000.0, 1.962)] {
        assert!((t_quantile(0.975, df) - quantile).abs() < 1e-3, "df {df}");
        assert!((t_cdf(quantile, df) - 0.975).abs() < 1e-4);
    }
    assert!((t_cdf(0.0, 5.0) - 0.5).abs() < 1e-12);
    // Differences 1..5: mean 3, sd 1.5811, t = 4.2426 on 4 df, two-sided p = 0.01324.
    let a = [2.0, 4.0, 6.0, 8.0, 10.0];
    let b = [1.0, 2.0, 3.0, 4.0, 5.0];
    let test = paired_t_test(&a, &b).unwrap();
    assert!((test.mean_diff - 3.0).abs() < 1e-12);
    assert!((test.sd_diff - 1.581_139).abs() < 1e-6);
    assert!((test.t - 4.242_641).abs() < 1e-6);
    assert_eq!(test.df, 4.0);
    assert!((test.p - 0.013_24).abs() < 1e-4, "{test:?}");
    assert!(test.p_less > 0.99);
    assert!(paired_t_test(&b, &a).unwrap().p_less < 0.01);
    assert!(paired_t_test(&a, &b[..4]).is_none());
    // Equal pairs: t = 0, nothing either way.
    let same = paired_t_test(&a, &a).unwrap();
    assert_eq!((same.t, same.p, same.p_less), (0.0, 1.0, 0.5));
    // Equal differences: infinite t, and p in its direction.
    let shifted: Vec<f64> = a.iter().map(|v| v + 1.0).collect();
    let sure = paired_t_test(&a, &shifted).unwrap();
    assert_eq!((sure.p, sure.p_less), (0.0, 0.0));
    assert_eq!(median(&[3.0, 1.0, 2.0, 10.0]), 2.5);
    let [low, high] = mean_interval_95(&b);
    assert!((low - 1.036_757).abs() < 1e-5 && (high - 4.963_243).abs() < 1e-5);
}

#[test]
fn small_p_values_keep_their_digits() {
    use adof_eval::stats::{t_cdf, t_sf};
    // Closed forms without cancellation: with 1 df (Cauchy) P(T > t) = atan(1 / t) / pi;
    // with 2 df, P(T > t) = 1 / (t^2 + 2 + t sqrt(t^2 + 2)).
    for t in [1e3, 1e6, 1e11] {
        let cauchy = (1.0f64 / t).atan() / std::f64::consts::PI;
        let two = 1.0 / (t * t + 2.0 + t * (t * t + 2.0).sqrt());
        assert!(
            (t_sf(t, 1.0) / cauchy - 1.0).abs() < 1e-6,
            "t {t}: {}",
            t_sf(t, 1.0)
        );
        assert!(
            (t_sf(t, 2.0) / two - 1.0).abs() < 1e-6,
            "t {t}: {}",
            t_sf(t, 2.0)
        );
        assert!((t_cdf(-t, 1.0) / cauchy - 1.0).abs() < 1e-6);
    }
    assert!(t_sf(1e11, 1.0) < 1e-10 && t_sf(1e11, 1.0) > 0.0);
    // A paired test whose p is far below 1e-10: 100 differences of 10 +- 1 (t about 100).
    let b: Vec<f64> = (0..100).map(f64::from).collect();
    let a: Vec<f64> = b
        .iter()
        .enumerate()
        .map(|(i, v)| v + 10.0 + if i % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let test = adof_eval::stats::paired_t_test(&a, &b).unwrap();
    assert!(test.p > 0.0 && test.p < 1e-10, "{test:?}");
    assert!((test.p - 2.0 * t_sf(test.t, 99.0)).abs() < 1e-300);
}

#[test]
fn t_quantiles_match_the_printed_tables() {
    // Student's t critical values (two-sided 95 % and 99 %, one-sided 95 %), as printed in
    // statistics tables to four decimals.
    for (p, df, table) in [
        (0.975, 1.0, 12.7062),
        (0.975, 2.0, 4.3027),
        (0.975, 5.0, 2.5706),
        (0.975, 10.0, 2.2281),
        (0.975, 30.0, 2.0423),
        (0.975, 120.0, 1.9799),
        (0.95, 10.0, 1.8125),
        (0.995, 20.0, 2.8453),
        (0.025, 10.0, -2.2281),
    ] {
        let t = adof_eval::stats::t_quantile(p, df);
        assert!(
            (t - table).abs() < 6e-5,
            "t({p}, {df}) = {t}, tables: {table}"
        );
        let back = adof_eval::stats::t_cdf(t, df);
        assert!((back - p).abs() < 1e-9, "cdf({t}, {df}) = {back}");
    }
}
