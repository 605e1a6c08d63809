//! Fuzzes the OpenCRG reader (`[road.profile] file = "....crg"`), a file users get from
//! elsewhere: any input must give a grid or a clean error, never a panic. A grid that reads
//! must give each of its long sections as a track or a clean error (a missing value), and the
//! centre track, read as a road at 20 m/s, a finite height at every time.
#![no_main]

use libfuzzer_sys::fuzz_target;
use susp::road::Road;
use susp::road::crg::{CrgGrid, CrgTrack};
use susp::road::profile::ProfileRoad;

fuzz_target!(|data: &[u8]| {
    let Ok(grid) = CrgGrid::parse("fuzz.crg", data) else {
        return;
    };
    for &v_m in &grid.v_m {
        let _ = grid.track("fuzz.crg", CrgTrack::AtV { v_m });
    }
    let Ok(loaded) = ProfileRoad::from_crg_bytes("fuzz.crg", data, CrgTrack::Centre, 20.0, 0.0)
    else {
        return;
    };
    let end_s = loaded.road.duration_s();
    for k in -2..=66 {
        let t_s = end_s * f64::from(k) / 64.0;
        let z_m = loaded.road.height(t_s);
        assert!(z_m.is_finite(), "height {z_m} at t = {t_s} s");
    }
});
