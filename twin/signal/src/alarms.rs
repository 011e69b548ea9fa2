//! Alarm rules over the online indicators ([`crate::online::Indicators`]): a rule is raised when
//! its quantity stays above `raise_above` for `raise_after_s`, and cleared when it stays below
//! `clear_below` (≤ `raise_above`: the hysteresis) for `clear_after_s`.

use crate::online::Indicators;
use serde::Serialize;

/// What a rule watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// The largest residual measured − twin over the last hop \[m\]: the twin no longer explains
    /// the probes (a contact, a crack, a change of the rig).
    ResidualPeak,
    /// `|A_½| / |A_1|` \[-\]: a half-frequency whirl (rub, oil whirl).
    HalfX,
    /// `|A_2| / |A_1|` \[-\]: 2X growth (rub, misalignment, a crack).
    TwoX,
    /// `|A_−1| / |A_1|` \[-\]: backward whirl.
    Backward,
    /// The non-synchronous RMS \[m\].
    NonSynchronous,
    /// The probe acceleration's crest factor over the hop \[-\]: impacts.
    Impact,
    /// The 1X amplitude's drift from its baseline against the twin's \[-\]: a change of the
    /// imbalance, the stiffness or the supports.
    OneXAmplitudeDrift,
    /// The 1X phase's drift from its baseline against the twin's \[rad\].
    OneXPhaseDrift,
}

impl Quantity {
    /// The quantity's value in `ind`.
    pub fn of(self, ind: &Indicators) -> f64 {
        match self {
            Quantity::ResidualPeak => ind.residual_peak_m,
            Quantity::HalfX => ind.half_x_ratio,
            Quantity::TwoX => ind.two_x_ratio,
            Quantity::Backward => ind.backward_ratio,
            Quantity::NonSynchronous => ind.non_synchronous_m,
            Quantity::Impact => ind.impact_crest,
            Quantity::OneXAmplitudeDrift => ind.one_x_amplitude_drift,
            Quantity::OneXPhaseDrift => ind.one_x_phase_drift_rad,
        }
    }
}

/// One rule.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlarmRule {
    /// The rule's name, as printed.
    pub name: String,
    /// What it watches.
    pub quantity: Quantity,
    /// Raised above this value (the quantity's unit).
    pub raise_above: f64,
    /// Cleared below this value (≤ `raise_above`).
    pub clear_below: f64,
    /// How long the quantity has to stay above `raise_above` before the rule is raised \[s\].
    pub raise_after_s: f64,
    /// How long it has to stay below `clear_below` before the rule is cleared \[s\].
    pub clear_after_s: f64,
}

/// A rule raised or cleared.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlarmEvent {
    /// Stream time of the indicators that decided it \[s\].
    pub t: f64,
    /// The rule.
    pub rule: String,
    /// `true` raised, `false` cleared.
    pub raised: bool,
    /// The quantity's value then.
    pub value: f64,
    /// The threshold crossed.
    pub threshold: f64,
}

#[derive(Debug, Clone, Copy, Default)]
struct RuleState {
    raised: bool,
    /// Since when the quantity has been beyond the threshold that would change the state \[s\].
    beyond_since: Option<f64>,
}

/// The rules and their states.
#[derive(Debug, Clone)]
pub struct Alarms {
    rules: Vec<AlarmRule>,
    state: Vec<RuleState>,
    raised_count: usize,
}

impl Alarms {
    /// The rules, all cleared.
    pub fn new(rules: Vec<AlarmRule>) -> Self {
        let state = vec![RuleState::default(); rules.len()];
        Self {
            rules,
            state,
            raised_count: 0,
        }
    }

    /// The rules.
    pub fn rules(&self) -> &[AlarmRule] {
        &self.rules
    }

    /// Times any rule was raised.
    pub fn raised_count(&self) -> usize {
        self.raised_count
    }

    /// Updates every rule with the next indicators; returns the rules raised or cleared.
    pub fn update(&mut self, ind: &Indicators) -> Vec<AlarmEvent> {
        let mut out = Vec::new();
        for (rule, st) in self.rules.iter().zip(&mut self.state) {
            let v = rule.quantity.of(ind);
            let (beyond, threshold) = if st.raised {
                (v < rule.clear_below, rule.clear_below)
            } else {
                (v > rule.raise_above, rule.raise_above)
            };
            if !beyond {
                st.beyond_since = None;
                continue;
            }
            let since = *st.beyond_since.get_or_insert(ind.t);
            let wait = if st.raised {
                rule.clear_after_s
            } else {
                rule.raise_after_s
            };
            if ind.t - since >= wait {
                st.raised = !st.raised;
                st.beyond_since = None;
                if st.raised {
                    self.raised_count += 1;
                }
                out.push(AlarmEvent {
                    t: ind.t,
                    rule: rule.name.clone(),
                    raised: st.raised,
                    value: v,
                    threshold,
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hysteresis_and_minimum_duration() {
        let mut alarms = Alarms::new(vec![AlarmRule {
            name: "residual".into(),
            quantity: Quantity::ResidualPeak,
            raise_above: 10.0,
            clear_below: 5.0,
            raise_after_s: 0.04,
            clear_after_s: 0.04,
        }]);
        let at = |t: f64, v: f64| Indicators {
            t,
            residual_peak_m: v,
            ..Default::default()
        };
        let mut events = Vec::new();
        // a 0.03 s spike: too short; then above from 0.2 s: raised at 0.25 s; 7 is inside the band;
        // below 5 from 0.4 s: cleared at 0.46 s (0.44 − 0.4 rounds below 0.04)
        for (t, v) in [
            (0.0, 1.0),
            (0.1, 12.0),
            (0.13, 12.0),
            (0.14, 1.0),
            (0.2, 11.0),
            (0.22, 11.0),
            (0.25, 11.0),
            (0.3, 7.0),
            (0.4, 4.0),
            (0.44, 4.0),
            (0.46, 4.0),
        ] {
            events.extend(alarms.update(&at(t, v)));
        }
        let summary: Vec<(f64, bool)> = events.iter().map(|e| (e.t, e.raised)).collect();
        assert_eq!(summary, vec![(0.25, true), (0.46, false)]);
        assert_eq!(alarms.raised_count(), 1);
    }
}
