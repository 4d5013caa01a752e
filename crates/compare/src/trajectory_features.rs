//! Measured features of an ascent trajectory, for checking the paper's qualitative findings:
//! the terminal zoom climb, an initial zoom, the descent to the altitude floor.

use ascent_vehicle::energy_height;
use serde::Serialize;

/// An ascent sampled at ascending times: states (h ft, V ft/s, gamma rad, W lb).
#[derive(Clone, Debug, Default, Serialize)]
pub struct AscentSamples {
    /// Times (s).
    pub time: Vec<f64>,
    /// Altitude (ft).
    pub altitude: Vec<f64>,
    /// Speed (ft/s).
    pub velocity: Vec<f64>,
    /// Flight-path angle (rad).
    pub flight_path_angle: Vec<f64>,
    /// Weight (lb).
    pub weight: Vec<f64>,
}

impl AscentSamples {
    /// (speed ft/s, altitude ft) at each sample: the trajectory in the h-V plane.
    pub fn velocity_altitude(&self) -> Vec<(f64, f64)> {
        self.velocity
            .iter()
            .copied()
            .zip(self.altitude.iter().copied())
            .collect()
    }

    /// Energy height E = h + V^2/(2 g0) at each sample (ft).
    pub fn energy(&self) -> Vec<f64> {
        self.altitude
            .iter()
            .zip(&self.velocity)
            .map(|(&h, &v)| energy_height(h, v))
            .collect()
    }
}

/// The final climb: from the last altitude minimum to the end.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct FinalClimb {
    /// Time the climb starts (s).
    pub start_time: f64,
    /// Altitude where it starts (ft).
    pub start_altitude: f64,
    /// Speed where it starts (ft/s).
    pub start_velocity: f64,
    /// Altitude gained (ft).
    pub altitude_gain: f64,
    /// Energy-height change over the climb divided by the final energy height (-).
    pub relative_energy_change: f64,
    /// Energy-height change over the climb divided by the altitude gained (-): near 0 for a
    /// zoom at constant energy, 1 when all the altitude is paid by the engine.
    pub energy_per_altitude: f64,
    /// Final energy height (ft).
    pub final_energy: f64,
}

impl FinalClimb {
    /// Energy-height change over the climb (ft).
    pub fn energy_change_ft(&self) -> f64 {
        self.relative_energy_change * self.final_energy
    }
}

/// The final climb of `s`: it starts at the last sample after which the altitude never
/// decreases again (a tolerance of 1 ft absorbs round-off).
pub fn final_climb(s: &AscentSamples) -> FinalClimb {
    let n = s.altitude.len();
    let mut start = n - 1;
    while start > 0 && s.altitude[start - 1] <= s.altitude[start] + 1.0 {
        start -= 1;
    }
    let e = s.energy();
    let gain = s.altitude[n - 1] - s.altitude[start];
    let de = e[n - 1] - e[start];
    FinalClimb {
        start_time: s.time[start],
        start_altitude: s.altitude[start],
        start_velocity: s.velocity[start],
        altitude_gain: gain,
        relative_energy_change: de / e[n - 1],
        energy_per_altitude: if gain > 0.0 { de / gain } else { f64::NAN },
        final_energy: e[n - 1],
    }
}

/// The steepest climb or dive during the first `window` seconds, measured as the altitude
/// change over that window and the energy change that paid for it.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct InitialSegment {
    /// Window length (s).
    pub window: f64,
    /// Altitude change over the window (ft).
    pub altitude_change: f64,
    /// Energy-height change over the window (ft).
    pub energy_change: f64,
    /// Lowest altitude reached in the window (ft).
    pub lowest_altitude: f64,
}

/// The first `window` seconds of `s`.
pub fn initial_segment(s: &AscentSamples, window: f64) -> InitialSegment {
    let end = s.time.partition_point(|&t| t <= s.time[0] + window).max(2) - 1;
    let e = s.energy();
    InitialSegment {
        window: s.time[end] - s.time[0],
        altitude_change: s.altitude[end] - s.altitude[0],
        energy_change: e[end] - e[0],
        lowest_altitude: s.altitude[..=end]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min),
    }
}

/// Speed at which the trajectory leaves the lowest part of its path: the speed at the last
/// sample within `margin` ft of its minimum altitude (ft/s), with that minimum (ft).
pub fn speed_leaving_floor(s: &AscentSamples, margin: f64) -> (f64, f64) {
    let lowest = s.altitude.iter().copied().fold(f64::INFINITY, f64::min);
    let last = s
        .altitude
        .iter()
        .rposition(|&h| h <= lowest + margin)
        .unwrap_or(0);
    (s.velocity[last], lowest)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(h: &[f64], v: &[f64]) -> AscentSamples {
        AscentSamples {
            time: (0..h.len()).map(|i| i as f64 * 10.0).collect(),
            altitude: h.to_vec(),
            velocity: v.to_vec(),
            flight_path_angle: vec![0.0; h.len()],
            weight: vec![1.0; h.len()],
        }
    }

    #[test]
    fn a_constant_energy_zoom_has_zero_energy_per_altitude() {
        // trade V for h at constant E = h + V^2 / (2 g0)
        let e = energy_height(100_000.0, 24_000.0);
        let h = [90_000.0, 100_000.0, 150_000.0, 200_000.0];
        let v: Vec<f64> = h
            .iter()
            .map(|&hh| ((e - hh) * 2.0 * ascent_vehicle::constants::G0).sqrt())
            .collect();
        let mut s = samples(&h, &v);
        s.altitude[0] = 110_000.0; // a dip before the climb
        let c = final_climb(&s);
        assert_eq!(c.start_altitude, 100_000.0);
        assert!(c.energy_per_altitude.abs() < 1e-9, "{c:?}");
        assert_eq!(c.altitude_gain, 100_000.0);
    }

    #[test]
    fn floor_departure_speed_is_read_at_the_last_low_sample() {
        let s = samples(
            &[38_000.0, 20_000.0, 20_050.0, 20_010.0, 60_000.0],
            &[5_800.0, 8_000.0, 12_000.0, 15_000.0, 20_000.0],
        );
        let (v, lowest) = speed_leaving_floor(&s, 500.0);
        assert_eq!((v, lowest), (15_000.0, 20_000.0));
    }
}
