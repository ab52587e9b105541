//! The OpenFOAM example, end to end: builds (when not yet built) the parcel library and
//! `icoUncoupledWallImpactParcelFoam` against Debian's OpenFOAM v1912, runs the bend case
//! (its committed settings, the default DEM tables, serial and on 2 ranks; the closed form
//! (`Allrun -closedForm`), the sized tables, Weibull; DEM tables with the DEM rebound and the
//! history table serial, on 2 and on 4 ranks, also at a 10x time step; a restart, serial and
//! continued on 2 ranks; parcels of 2 carriers; carriers of 54-152 um) and checks conservation at every write
//! time against the parcels' `apiLoad` fields, the per-face fields `apiReleased`/`apiDeposited`
//! against the per-patch totals, serial = parallel = restarted to 1e-6, the load chains, and
//! every logged impact recomputed through the library (ctypes) (`openfoam-example/check.py`). Without OpenFOAM it prints SKIP and passes, unless
//! `WALLIMPACT_REQUIRE_OPENFOAM=1` (CI), where a missing OpenFOAM is a failure.

mod openfoam_support;

#[test]
fn openfoam_bend_case_serial_and_parallel() {
    openfoam_support::run_check(
        "openfoam_bend_case_serial_and_parallel",
        "check.py",
        "openfoam-example/build/runs/*/log.*",
    );
}
