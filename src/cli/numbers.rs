//! Numbers on the command line: every numeric flag is parsed here, under the same rule as a
//! number in a scenario file (finite, at most 1e12 in magnitude, not subnormal),
//! plus the flag's own range. An error names the value (abbreviated when long); clap adds the
//! flag.

use fjm_sim::scenario::number_problem;

use super::error::CliError;

/// `text` itself when short, else its first 24 characters and its length: an error line never
/// echoes a 4,000-digit number whole.
pub fn abbreviate(text: &str) -> String {
    let n = text.chars().count();
    if n <= 40 {
        return text.to_string();
    }
    format!("{}… ({n} characters)", text.chars().take(24).collect::<String>())
}

/// What is wrong with a number as a value (the scenario-file rule,
/// [`fjm_sim::scenario::number_problem`]), if anything.
pub fn problem(x: f64) -> Option<&'static str> {
    number_problem("", x)
}

/// Parses one number under [`problem`]'s rule.
pub fn number(s: &str) -> Result<f64, String> {
    let x = s.trim().parse::<f64>().map_err(|_| format!("`{}` is not a number", abbreviate(s)))?;
    match problem(x) {
        Some(why) => Err(format!("`{}` {why}", abbreviate(s))),
        None => Ok(x),
    }
}

/// A number in `[min, max]` (after [`number`]'s rule).
fn in_range(s: &str, min: f64, max: f64, what: &str) -> Result<f64, String> {
    let x = number(s)?;
    if (min..=max).contains(&x) {
        Ok(x)
    } else {
        Err(format!("{what} must lie in [{min:e}, {max:e}], got {}", abbreviate(s)))
    }
}

/// `plant --t`: a time in s, any finite number under the rule.
pub fn time(s: &str) -> Result<f64, String> {
    number(s)
}

/// `analyze --kappa`: κ in (0, [`fjm_control::KAPPA_MAX`]].
pub fn kappa(s: &str) -> Result<f64, String> {
    let x = number(s)?;
    if x > 0.0 && x <= fjm_control::KAPPA_MAX {
        Ok(x)
    } else {
        Err(format!("κ must lie in (0, 1e6], got {}", abbreviate(s)))
    }
}

/// `analyze --pole-limit`: a positive number, or `inf` for none.
pub fn pole_limit(s: &str) -> Result<f64, String> {
    if matches!(s.trim(), "inf" | "+inf" | "infinity" | "+infinity" | "Infinity") {
        return Ok(f64::INFINITY);
    }
    let x = number(s)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(format!("must be > 0 (or `inf` for none), got {}", abbreviate(s)))
    }
}

/// `analyze --control-rate`: a rate in [1e-3, 1e9] Hz.
pub fn control_rate(s: &str) -> Result<f64, String> {
    in_range(s, 1e-3, 1e9, "a control rate [Hz]")
}

/// `check --inertia-from-geometry`: a density in [1e-3, 1e5] kg/m³ (air is 1.2, osmium
/// 2.26e4).
pub fn density(s: &str) -> Result<f64, String> {
    in_range(s, 1e-3, 1e5, "a density [kg/m^3]")
}

/// `--max-steps`: the work budget of a run, a whole number of RK4 steps in [1, 1e15].
pub fn max_steps(s: &str) -> Result<f64, String> {
    let x = s.trim().parse::<f64>().map_err(|_| format!("`{}` is not a number", abbreviate(s)))?;
    if x.is_finite() && (1.0..=1e15).contains(&x) && x.fract() == 0.0 {
        Ok(x)
    } else {
        Err(format!("a step budget must be a whole number in [1, 1e15], got {}", abbreviate(s)))
    }
}

/// Parses a comma-separated list of numbers (each under [`problem`]'s rule), naming the option in the error.
pub fn parse_vector(option: &str, s: &str) -> Result<Vec<f64>, CliError> {
    s.split(',')
        .map(|t| t.trim())
        .enumerate()
        .map(|(k, t)| {
            if t.is_empty() {
                return Err(CliError::input(format!("{option}: value {} is empty", k + 1)));
            }
            match t.parse::<f64>() {
                Ok(v) => match problem(v) {
                    None => Ok(v),
                    Some(why) => Err(CliError::input(format!("{option}: value {} (`{}`) {why}", k + 1, abbreviate(t)))),
                },
                Err(_) => Err(CliError::input(format!("{option}: value {} (`{}`) is not a number", k + 1, abbreviate(t)))),
            }
        })
        .collect()
}

/// Checks a vector's length against the number of joints.
pub fn expect_len(option: &str, v: &[f64], n: usize) -> Result<(), CliError> {
    if v.len() != n {
        return Err(CliError::input(format!("{option}: expected {n} values (one per degree of freedom), got {}", v.len())));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_refuses_what_a_scenario_refuses() {
        for bad in ["nan", "NaN", "inf", "-inf", "1e13", "-1e300", "5e-324", "1e-310", "x", "", "1,2"] {
            assert!(number(bad).is_err(), "{bad}");
        }
        for good in ["0", "-0", "1", "-2.5", "1e12", "1e-300"] {
            assert!(number(good).is_ok(), "{good}");
        }
        assert!(number(&"9".repeat(4000)).unwrap_err().contains("(4000 characters)"));
    }

    #[test]
    fn flag_ranges() {
        assert!(kappa("0").is_err() && kappa("1e6").is_ok() && kappa("1.1e6").is_err());
        assert!(pole_limit("inf").unwrap().is_infinite() && pole_limit("0").is_err() && pole_limit("nan").is_err());
        assert!(control_rate("1e-300").is_err() && control_rate("1000").is_ok());
        assert!(density("0").is_err() && density("7850").is_ok());
        assert!(max_steps("1e10").is_ok() && max_steps("0.5").is_err() && max_steps("1.5").is_err() && max_steps("inf").is_err());
    }
}
