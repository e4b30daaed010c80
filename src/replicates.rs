//! Statistics over replicate runs: runs of one scene that differ only in their random seed
//! (their packing) give a column of a CSV (a probe's or the time series') at the same steps;
//! the mean across runs with its two-sided 95% Student-t interval, at every step the runs
//! share, and of each run's average over a time window (the seed's error bars).

use crate::csv;
use crate::error::SceneError;
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::path::{Path, PathBuf};

/// One column of several runs, aligned on the steps all of them reached.
#[derive(Clone, Debug, PartialEq)]
pub struct Replicates {
    pub column: String,
    pub files: Vec<PathBuf>,
    pub steps: Vec<u64>,
    pub times: Vec<f64>,
    /// `values[run][k]` at `steps[k]`.
    pub values: Vec<Vec<f64>>,
}

/// A mean over runs and its interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation across runs.
    pub sd: f64,
    /// Half-width of the two-sided 95% t-interval: t(0.975, n − 1) sd / sqrt(n).
    pub half_width: f64,
}

impl Interval {
    /// Needs at least two finite values.
    pub fn of(x: &[f64]) -> Interval {
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        let t = StudentsT::new(0.0, 1.0, (n - 1) as f64).expect("n ≥ 2").inverse_cdf(0.975);
        Interval { n, mean, sd, half_width: t * sd / (n as f64).sqrt() }
    }
}

/// Rows of one CSV whose `filter` column (if any) holds the given value: (step, time, value).
fn read_one(path: &Path, column: &str, filter: Option<(&str, &str)>) -> Result<Vec<(u64, f64, f64)>, SceneError> {
    let key = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::in_file(&key, format!("cannot be read: {e}")))?;
    let malformed = |why: String| SceneError::in_file(&key, format!("is not a CSV file: {why}"));
    let mut records = csv::records(&text);
    let header: Vec<String> = match records.next() {
        Some(r) => r.map_err(malformed)?.fields.iter().map(|f| f.to_string()).collect(),
        None => Vec::new(),
    };
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| {
            SceneError::in_file(&key, format!("has no column `{name}` (its columns: {})", header.join(", ")))
        })
    };
    let (c_step, c_time, c_value) = (col("step")?, col("time")?, col(column)?);
    let c_filter = filter.map(|(name, value)| col(name).map(|c| (c, value))).transpose()?;
    let mut rows = Vec::new();
    for record in records {
        let record = record.map_err(malformed)?;
        let f = &record.fields;
        if let Some((c, want)) = c_filter {
            if f.get(c).map(|v| v.as_ref()) != Some(want) {
                continue;
            }
        }
        let at = format!("{key}:{}", record.line);
        let number = |c: usize| -> Result<f64, SceneError> {
            f.get(c)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| SceneError::in_file(&at, format!("has a column `{}` that is not a number", header[c])))
        };
        rows.push((number(c_step)? as u64, number(c_time)?, number(c_value)?));
    }
    Ok(rows)
}

impl Replicates {
    /// `column` of each file (only the rows where `filter`'s column equals its value, e.g. one
    /// bin of a bins probe), on the steps every file has.
    pub fn read(files: &[PathBuf], column: &str, filter: Option<(&str, &str)>) -> Result<Self, SceneError> {
        if files.len() < 2 {
            return Err(SceneError::new("FILES", "an interval needs at least two replicate runs"));
        }
        let runs = files.iter().map(|f| read_one(f, column, filter)).collect::<Result<Vec<_>, _>>()?;
        let mut steps: Vec<(u64, f64)> = runs[0].iter().map(|r| (r.0, r.1)).collect();
        for run in &runs[1..] {
            steps.retain(|(s, _)| run.iter().any(|r| r.0 == *s));
        }
        if steps.is_empty() {
            return Err(SceneError::new("FILES", "the runs share no step: are they replicates of one scene?"));
        }
        let values = runs
            .iter()
            .map(|run| steps.iter().map(|(s, _)| run.iter().find(|r| r.0 == *s).expect("shared step").2).collect())
            .collect();
        Ok(Replicates {
            column: column.to_string(),
            files: files.to_vec(),
            steps: steps.iter().map(|s| s.0).collect(),
            times: steps.iter().map(|s| s.1).collect(),
            values,
        })
    }

    /// The interval across runs at each shared step.
    pub fn per_step(&self) -> Vec<Interval> {
        (0..self.steps.len()).map(|k| Interval::of(&self.values.iter().map(|v| v[k]).collect::<Vec<_>>())).collect()
    }

    /// Each run's mean over the steps with time in [from, to], and their interval; None when
    /// no shared step lies in the window.
    pub fn window(&self, from: f64, to: f64) -> Option<(Vec<f64>, Interval)> {
        let ks: Vec<usize> = (0..self.times.len()).filter(|&k| self.times[k] >= from && self.times[k] <= to).collect();
        if ks.is_empty() {
            return None;
        }
        let means: Vec<f64> =
            self.values.iter().map(|v| ks.iter().map(|&k| v[k]).sum::<f64>() / ks.len() as f64).collect();
        let i = Interval::of(&means);
        Some((means, i))
    }

    /// step, time, n, mean, sd, half-width, lo, hi and each run's value.
    pub fn csv(&self) -> String {
        let mut out = String::from("step,time,n,mean,sd,half_width_95,lo_95,hi_95");
        for k in 0..self.values.len() {
            out.push_str(&format!(",run{}", k + 1));
        }
        out.push('\n');
        for (k, i) in self.per_step().iter().enumerate() {
            out.push_str(&format!(
                "{},{:e},{},{:e},{:e},{:e},{:e},{:e}",
                self.steps[k],
                self.times[k],
                i.n,
                i.mean,
                i.sd,
                i.half_width,
                i.mean - i.half_width,
                i.mean + i.half_width
            ));
            for v in &self.values {
                out.push_str(&format!(",{:e}", v[k]));
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_use_the_students_t_quantile() {
        // t(0.975, 2) = 4.302653, t(0.975, 4) = 2.776445 (tables)
        let i = Interval::of(&[1.0, 2.0, 3.0]);
        assert_eq!((i.n, i.mean, i.sd), (3, 2.0, 1.0));
        assert!((i.half_width - 4.302653 / 3f64.sqrt()).abs() < 1e-6, "{i:?}");
        let i = Interval::of(&[0.0, 1.0, 2.0, 3.0, 4.0]);
        assert!((i.half_width - 2.776445 * 2.5f64.sqrt() / 5f64.sqrt()).abs() < 1e-6, "{i:?}");
    }

    #[test]
    fn runs_align_on_their_shared_steps_and_filters_pick_rows() {
        let dir = std::env::temp_dir().join(format!("polydem-replicates-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.csv");
        let b = dir.join("b.csv");
        std::fs::write(&a, "step,time,bin,s\n0,0,0,1\n0,0,1,10\n10,0.5,0,2\n10,0.5,1,20\n20,1,0,3\n20,1,1,30\n")
            .unwrap();
        std::fs::write(&b, "step,time,bin,s\n0,0,0,3\n0,0,1,30\n10,0.5,0,4\n10,0.5,1,40\n").unwrap();
        let r = Replicates::read(&[a.clone(), b.clone()], "s", Some(("bin", "1"))).unwrap();
        assert_eq!(r.steps, vec![0, 10]);
        assert_eq!(r.values, vec![vec![10.0, 20.0], vec![30.0, 40.0]]);
        assert_eq!(r.per_step()[1].mean, 30.0);
        let (means, i) = r.window(0.0, 0.5).unwrap();
        assert_eq!(means, vec![15.0, 35.0]);
        assert_eq!(i.mean, 25.0);
        assert!(r.window(2.0, 3.0).is_none());
        assert_eq!(r.csv().lines().count(), 3);
        let e = Replicates::read(&[a.clone(), b.clone()], "index", None).unwrap_err();
        assert!(e.message.contains("no column `index`") && e.message.contains("step, time, bin, s"), "{e}");
        // a file's error, not the scene's
        assert!(e.to_string().starts_with(&format!("`{}` has no column", a.display())), "{e}");
        let e = Replicates::read(&[a.clone()], "s", None).unwrap_err();
        assert!(e.message.contains("at least two"), "{e}");
        std::fs::write(&b, "step,time,bin,s\n0,0,0,x\n").unwrap();
        let e = Replicates::read(&[a, b], "s", None).unwrap_err();
        assert!(e.key.ends_with("b.csv:2") && e.message.contains("`s` that is not a number"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
