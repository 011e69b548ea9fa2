//! The run's time series, chunk by chunk.

use crate::common::{rgb, send_scalars, style_series, RecResult};
use rerun::RecordingStream;
use twin::model::RunSpec;
use twin::signals::Signals;

/// What the series need between chunks: whether they are styled, the last motor angle (the
/// keyphasor's pulse at a turn that falls between two chunks).
#[derive(Default)]
pub(super) struct Series {
    styled: bool,
    slosh_styled: bool,
    stations_styled: bool,
    last_theta: Option<f64>,
}

/// Path, legend, colour of each series of one value per sample.
const SERIES: [(&str, &str, [u8; 3]); 18] = [
    ("/signals/disc/x", "X [m]", [220, 60, 60]),
    ("/signals/disc/y", "Y [m]", [60, 120, 220]),
    ("/signals/disc/z", "Z [m]", [60, 170, 80]),
    ("/signals/disc/spin_speed", "disc φ̇ [rad/s]", [220, 120, 40]),
    ("/signals/motor/speed", "motor θ̇ [rad/s]", [90, 90, 90]),
    ("/signals/disc/psi", "ψ [rad]", [150, 70, 200]),
    ("/signals/disc/orbit_radius", "√(X²+Y²) [m]", [40, 40, 160]),
    ("/signals/energy", "energy [J]", [120, 120, 40]),
    ("/signals/work/drive", "drive work [J]", [40, 150, 60]),
    ("/signals/work/dissipated", "dissipated [J]", [200, 60, 40]),
    ("/signals/drive/motor_torque", "T_M [N m]", [90, 90, 90]),
    ("/signals/drive/torque_on_bit", "TOB [N m]", [200, 40, 40]),
    ("/signals/drive/rub_torque", "T_Rb [N m]", [230, 150, 30]),
    ("/signals/drive/weight_on_bit", "W [N]", [120, 70, 30]),
    ("/signals/drive/axial_load", "P(t) [N]", [60, 140, 140]),
    ("/fluid/added_mass", "m_a [kg]", [90, 150, 220]),
    ("/signals/drive/stuck", "bit stuck (1)", [200, 40, 40]),
    (
        "/signals/drive/tachometer",
        "once-per-rev (1)",
        [40, 40, 40],
    ),
];

impl Series {
    pub fn log(&mut self, rec: &RecordingStream, spec: &RunSpec, s: &Signals) -> RecResult {
        if s.is_empty() {
            return Ok(());
        }
        if !self.styled {
            self.styled = true;
            for (path, name, [r, g, b]) in &SERIES {
                style_series(rec, path, name, rgb(*r, *g, *b))?;
            }
        }
        let d = &s.drive;
        let added = vec![spec.rig().lateral_added_mass(); s.len()];
        let stuck: Vec<f64> = d.stuck.iter().map(|&b| f64::from(u8::from(b))).collect();
        let turn = |theta: f64| (theta / std::f64::consts::TAU).floor();
        let mut previous = self.last_theta;
        let tachometer: Vec<f64> = s
            .theta
            .iter()
            .map(|&theta| {
                let pulse = previous.is_some_and(|p| turn(p) != turn(theta));
                previous = Some(theta);
                f64::from(u8::from(pulse))
            })
            .collect();
        self.last_theta = previous;
        let values: [&[f64]; 18] = [
            &s.x,
            &s.y,
            &s.z,
            &s.phi_rate,
            &s.theta_rate,
            &s.psi(),
            &s.orbit_radius(),
            &s.energy,
            &s.drive_work,
            &s.dissipated,
            &d.motor_torque,
            &d.torque_on_bit,
            &d.rub_torque,
            &d.weight_on_bit,
            &d.axial_load,
            &added,
            &stuck,
            &tachometer,
        ];
        for ((path, _, _), v) in SERIES.iter().zip(values) {
            send_scalars(rec, path, &s.time, v)?;
        }
        for (i, channel) in s.slosh.iter().enumerate() {
            let (mode, axis) = (i / 2 + 1, if i % 2 == 0 { "x" } else { "y" });
            let path = format!("/fluid/modes/{mode}/{axis}");
            if !self.slosh_styled {
                style_series(
                    rec,
                    &path,
                    &format!("q_{mode},{axis} [m]"),
                    rgb(40 + (40 * mode as u8).min(200), 120, 220),
                )?;
            }
            send_scalars(rec, &path, &s.time, channel)?;
        }
        self.slosh_styled |= !s.slosh.is_empty();
        if s.shaft_nodes.len() == s.len() {
            self.log_stations(rec, spec, s)?;
        }
        Ok(())
    }

    /// The segmented shaft at the rub screw's height, at midspan and at the bit (its bottom
    /// end), every sample: X and Y interpolated between the two nodes around each height.
    fn log_stations(&mut self, rec: &RecordingStream, spec: &RunSpec, s: &Signals) -> RecResult {
        let p = spec.rig().params();
        let stations = [
            ("rub_screw", p.rub_screw.height),
            ("midspan", 0.5 * p.shaft.length),
            ("bit", 0.0),
        ];
        for (name, height) in stations {
            let (mut x, mut y) = (Vec::with_capacity(s.len()), Vec::with_capacity(s.len()));
            for nodes in &s.shaft_nodes {
                let [a, b] = twin::signals::shaft_station_xy(nodes, height);
                x.push(a);
                y.push(b);
            }
            for (axis, v, color) in [("x", &x, [220, 60, 60]), ("y", &y, [60, 120, 220])] {
                let path = format!("/signals/shaft/{name}/{axis}");
                if !self.stations_styled {
                    let [r, g, b] = color;
                    style_series(
                        rec,
                        &path,
                        &format!("shaft at {name}: {axis} [m]"),
                        rgb(r, g, b),
                    )?;
                }
                send_scalars(rec, &path, &s.time, v)?;
            }
        }
        self.stations_styled = true;
        Ok(())
    }
}
