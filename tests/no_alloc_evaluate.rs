//! wi_evaluate and wi_evaluate_batch allocate nothing on the success path, counted as in
//! tests/no_alloc.rs: every model kind (closed form, coverage, sized and history tables,
//! Weibull), the own carrier and other diameters (the closed form's and Weibull's sized path
//! builds no parameter set), a bare carrier, histories inside and above [0, 1], clamped answers. A
//! refused query (its message allocates) is the control that the counter counts.

use std::ffi::CString;
use wallimpact::ffi::{self, WiQuery, WiResult, WI_CLAMPED, WI_OK};

mod alloc_support;
use alloc_support::allocations_in;

#[test]
fn evaluate_allocates_nothing_on_success() {
    let root = env!("CARGO_MANIFEST_DIR");
    let path = |f: &str| CString::new(format!("{root}/tables/{f}")).unwrap();
    let (cov, wb) = (path("table1-elastic-coverage.json"), path("table1-elastic.weibull.json"));
    let (sized, hist) = (path("table1-elastic-sizes.json"), path("table1-elastic-history.json"));
    let models = [
        ("closed form", ffi::wi_model_closed_form()),
        ("coverage table", unsafe { ffi::wi_model_from_table(cov.as_ptr()) }),
        ("sized table", unsafe { ffi::wi_model_from_table(sized.as_ptr()) }),
        ("history table", unsafe { ffi::wi_model_from_table(hist.as_ptr()) }),
        ("weibull", unsafe { ffi::wi_model_weibull(wb.as_ptr()) }),
    ];
    let mut queries = Vec::new();
    for d in [0.0, 60e-6, 100e-6, 140e-6, 1e-2] {
        for rem in [0.0, 0.3, 1.0] {
            for v in [0.0, 3.0, 15.0, 40.0] {
                for history in [0.0, 0.6, 1.5] {
                    queries.push(WiQuery {
                        speed_m_s: v,
                        angle_rad: 0.9,
                        spin_y_rad_s: 3e4,
                        remaining: rem,
                        carrier_diameter_m: d,
                        history,
                    });
                }
            }
        }
    }
    let mut out = vec![WiResult::default(); queries.len()];
    for (name, m) in models {
        assert!(!m.is_null(), "{name}");
        let mut statuses = Vec::with_capacity(queries.len() + 1);
        let n = allocations_in(|| {
            for q in &queries {
                let mut r = WiResult::default();
                statuses.push(unsafe { ffi::wi_evaluate(m, q, &mut r) });
            }
            statuses.push(unsafe { ffi::wi_evaluate_batch(m, queries.len(), queries.as_ptr(), out.as_mut_ptr()) });
        });
        assert!(statuses.iter().all(|&s| s == WI_OK || s == WI_CLAMPED), "{name}: {statuses:?}");
        assert_eq!(n, 0, "{name}: {n} allocations on the success path");
        let bad = WiQuery { carrier_diameter_m: -1.0, ..queries[1] };
        let mut r = WiResult::default();
        let control = allocations_in(|| {
            assert_ne!(unsafe { ffi::wi_evaluate(m, &bad, &mut r) }, WI_OK);
        });
        assert!(control > 0, "{name}: the refused query's message was not counted");
        unsafe { ffi::wi_model_free(m) };
    }
}
