//! Loop latency and jitter with HdrHistogram (ns, 3 significant digits), the figures of
//! docs/design.md "What the logger measures": sense-to-actuate, per-hop latency, controller
//! compute, tick jitter.
//!
//! Histograms are sized when built (1 ns to 100 s) and never resize, so recording does not
//! allocate.

use hdrhistogram::Histogram;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// [ns] The largest value a histogram holds; larger ones are clamped to it and counted.
pub const MAX_TRACKED_NS: u64 = 100_000_000_000;

/// One figure's histogram; serialised in HdrHistogram's V2 format.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Figure {
    #[serde(with = "histogram_v2")]
    histogram: Histogram<u64>,
    /// Values above [`MAX_TRACKED_NS`], recorded at the maximum.
    pub clamped: u64,
}

impl Default for Figure {
    fn default() -> Self {
        Self {
            histogram: Histogram::new_with_bounds(1, MAX_TRACKED_NS, 3)
                .expect("valid HdrHistogram bounds"),
            clamped: 0,
        }
    }
}

/// HdrHistogram's usual summary of one figure.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub count: u64,
    pub p50_ns: u64,
    pub p90_ns: u64,
    pub p99_ns: u64,
    pub p999_ns: u64,
    pub p9999_ns: u64,
    pub max_ns: u64,
    pub mean_ns: f64,
}

impl Figure {
    /// Records one value [ns]; 0 is recorded as 1 ns (the histogram's floor).
    #[inline]
    pub fn record(&mut self, ns: u64) {
        let v = if ns > MAX_TRACKED_NS {
            self.clamped += 1;
            MAX_TRACKED_NS
        } else {
            ns.max(1)
        };
        let _ = self.histogram.record(v);
    }

    /// Count, percentiles, max and mean.
    pub fn summary(&self) -> Summary {
        let h = &self.histogram;
        if h.is_empty() {
            return Summary::default();
        }
        Summary {
            count: h.len(),
            p50_ns: h.value_at_quantile(0.5),
            p90_ns: h.value_at_quantile(0.9),
            p99_ns: h.value_at_quantile(0.99),
            p999_ns: h.value_at_quantile(0.999),
            p9999_ns: h.value_at_quantile(0.9999),
            max_ns: h.max(),
            mean_ns: h.mean(),
        }
    }

    /// The value at quantile q [ns], 0 when empty.
    pub fn quantile(&self, q: f64) -> u64 {
        if self.histogram.is_empty() {
            0
        } else {
            self.histogram.value_at_quantile(q)
        }
    }

    /// HdrHistogram's percentile-distribution text (the `.hgrm` format of
    /// `outputPercentileDistribution`), values in microseconds, 5 ticks per half distance:
    /// what HdrHistogram's plotter reads.
    pub fn percentile_distribution(&self) -> String {
        let h = &self.histogram;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{:>12} {:>14} {:>10} {:>14}\n",
            "Value", "Percentile", "TotalCount", "1/(1-Percentile)"
        );
        if !h.is_empty() {
            for v in h.iter_quantiles(5) {
                let q = v.quantile_iterated_to();
                let value_us = v.value_iterated_to() as f64 / 1000.0;
                if q < 1.0 {
                    let _ = writeln!(
                        out,
                        "{value_us:>12.3} {q:>14.12} {:>10} {:>14.2}",
                        v.count_since_last_iteration(),
                        1.0 / (1.0 - q)
                    );
                } else {
                    let _ = writeln!(
                        out,
                        "{value_us:>12.3} {q:>14.12} {:>10}",
                        v.count_since_last_iteration()
                    );
                }
            }
        }
        let _ = writeln!(
            out,
            "#[Mean    = {:>12.3}, StdDeviation   = {:>12.3}]",
            if h.is_empty() { 0.0 } else { h.mean() / 1000.0 },
            if h.is_empty() {
                0.0
            } else {
                h.stdev() / 1000.0
            }
        );
        let _ = writeln!(
            out,
            "#[Max     = {:>12.3}, Total count    = {:>12}]",
            h.max() as f64 / 1000.0,
            h.len()
        );
        let _ = writeln!(
            out,
            "#[Buckets = {:>12}, SubBuckets     = {:>12}]",
            h.buckets(),
            h.distinct_values()
        );
        out
    }
}

/// Every latency figure of a run.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct LatencyFigures {
    /// sensor_k published → command_k received by the plant (plant's stamps).
    pub sense_to_actuate: Figure,
    /// controller: sensor received → command published.
    pub controller_compute: Figure,
    /// actual start of plant tick k − (t0 + k · dt), real-time runs only.
    pub tick_jitter: Figure,
    /// sensor published → received by the controller.
    pub hop_sensor: Figure,
    /// reference published → received by the controller (published ahead: about the
    /// reference lead, 16 ticks in real time).
    pub hop_reference: Figure,
    /// command published → received by the plant.
    pub hop_command: Figure,
    /// state published by the plant → received by the logger. Mostly the logger's own
    /// schedule, not the transport: in real time it wakes once a tick, halfway between
    /// deadlines (about 0.5 ms here), and in lockstep it drains in batches.
    pub hop_state: Figure,
}

/// `report.json`'s `latency` object.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LatencySummary {
    pub sense_to_actuate: Summary,
    pub controller_compute: Summary,
    pub tick_jitter: Summary,
    pub hop: HopSummary,
}

/// Per-hop summaries.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct HopSummary {
    pub sensor: Summary,
    pub reference: Summary,
    pub command: Summary,
    /// Absent from runs written before the `state` topic.
    #[serde(default)]
    pub state: Summary,
}

impl LatencyFigures {
    pub fn summary(&self) -> LatencySummary {
        LatencySummary {
            sense_to_actuate: self.sense_to_actuate.summary(),
            controller_compute: self.controller_compute.summary(),
            tick_jitter: self.tick_jitter.summary(),
            hop: HopSummary {
                sensor: self.hop_sensor.summary(),
                reference: self.hop_reference.summary(),
                command: self.hop_command.summary(),
                state: self.hop_state.summary(),
            },
        }
    }

    /// (file stem, figure) of every figure, for `latency/<figure>.hgrm`.
    pub fn named(&self) -> [(&'static str, &Figure); 7] {
        [
            ("sense_to_actuate", &self.sense_to_actuate),
            ("controller_compute", &self.controller_compute),
            ("tick_jitter", &self.tick_jitter),
            ("hop_sensor", &self.hop_sensor),
            ("hop_reference", &self.hop_reference),
            ("hop_command", &self.hop_command),
            ("hop_state", &self.hop_state),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_a_known_distribution() {
        let mut f = Figure::default();
        for v in 1..=10_000u64 {
            f.record(v * 1000);
        }
        let s = f.summary();
        assert_eq!(s.count, 10_000);
        let close = |a: u64, b: u64| (a as f64 - b as f64).abs() <= 0.001 * b as f64 + 1.0;
        assert!(close(s.p50_ns, 5_000_000), "{s:?}");
        assert!(close(s.p99_ns, 9_900_000), "{s:?}");
        assert!(close(s.max_ns, 10_000_000), "{s:?}");
    }

    #[test]
    fn hgrm_text_has_the_plotters_layout() {
        let mut f = Figure::default();
        for v in [1000, 2000, 3000, 50_000] {
            f.record(v);
        }
        let text = f.percentile_distribution();
        assert!(
            text.starts_with("       Value     Percentile TotalCount 1/(1-Percentile)\n\n"),
            "{text}"
        );
        assert!(text.contains("Total count    =            4]"), "{text}");
        // every data line parses as value, percentile, count
        for line in text.lines().skip(2).take_while(|l| !l.starts_with('#')) {
            let cols: Vec<f64> = line
                .split_whitespace()
                .map(|c| c.parse().unwrap())
                .collect();
            assert!(cols.len() >= 3, "{line}");
        }
    }

    #[test]
    fn huge_values_are_clamped_and_counted() {
        let mut f = Figure::default();
        f.record(u64::MAX);
        assert_eq!(f.clamped, 1);
        assert_eq!(f.summary().count, 1);
    }
}

/// A histogram as HdrHistogram's V2 bytes (its own exact, portable format).
mod histogram_v2 {
    use hdrhistogram::serialization::{Deserializer, Serializer, V2Serializer};
    use hdrhistogram::Histogram;

    pub fn serialize<S: serde::Serializer>(h: &Histogram<u64>, s: S) -> Result<S::Ok, S::Error> {
        let mut bytes = Vec::new();
        V2Serializer::new()
            .serialize(h, &mut bytes)
            .map_err(|e| serde::ser::Error::custom(format!("{e:?}")))?;
        s.serialize_bytes(&bytes)
    }

    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Histogram<u64>, D::Error> {
        let bytes: Vec<u8> = serde::Deserialize::deserialize(d)?;
        Deserializer::new()
            .deserialize(&mut bytes.as_slice())
            .map_err(|e| serde::de::Error::custom(format!("{e:?}")))
    }
}
