//! Any bytes given to the table reader: refused with a message, or a table that builds a
//! model whose answers stay in [0, 1]. Never a panic, never unbounded memory.
#![no_main]

use libfuzzer_sys::fuzz_target;
use wallimpact::model::table::{Table, TableModel};
use wallimpact::model::{DetachmentModel, Impact};

fuzz_target!(|data: &[u8]| {
    match Table::from_slice(data) {
        Err(e) => assert!(!e.to_string().is_empty()),
        Ok(t) => {
            let m = TableModel::new(t);
            for (v, a, w) in [(0.0, 0.0, 0.0), (3.3, 0.7, 1e4), (1e6, 1.5707963267948966, -1e12)] {
                let f = m.evaluate(&Impact { speed_m_s: v, angle_rad: a, spin_y_rad_s: w }).detachment.fraction;
                assert!((0.0..=1.0).contains(&f));
            }
        }
    }
});
