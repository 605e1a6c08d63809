//! Fuzzes the measured-profile CSV reader (`[road.profile] file = "....csv"`), a file users get
//! from elsewhere: any input must give a road or a clean error, never a panic, read both as a
//! distance profile at 20 m/s and as a time series. A road that reads must give a finite height
//! at every time, before, inside and after its samples.
#![no_main]

use libfuzzer_sys::fuzz_target;
use susp::road::Road;
use susp::road::profile::ProfileRoad;

fuzz_target!(|data: &[u8]| {
    for (speed_m_s, fade_in_s) in [(Some(20.0), 0.0), (None, 0.05)] {
        let Ok(loaded) = ProfileRoad::from_csv_bytes("fuzz.csv", data, speed_m_s, fade_in_s) else {
            continue;
        };
        let road = loaded.road;
        let end_s = road.duration_s();
        for k in -2..=66 {
            let t_s = end_s * f64::from(k) / 64.0;
            let z_m = road.height(t_s);
            assert!(z_m.is_finite(), "height {z_m} at t = {t_s} s");
        }
        // every warning formats
        let _: Vec<String> = loaded.warnings.iter().map(ToString::to_string).collect();
    }
});
