//! The transient OpenFOAM case, end to end: builds (when not yet built) the parcel library and
//! `DPMWallImpactFoam` (v1912's DPMFoam with the wallimpact cloud) against Debian's OpenFOAM
//! v1912, runs `openfoam-example/case-dpm` (a transient k-epsilon air flow through the bend,
//! carriers with turbulent dispersion, the wallImpactDetachment model) serial and on 2 ranks, and
//! checks each run's conservation at every write time against the parcels' `apiLoad` fields,
//! the impacts on both walls, that the dispersion is on, and serial = 2 ranks within the
//! carriers' sampling noise (the dispersion is random; `openfoam-example/check_dpm.py`). Without
//! OpenFOAM it prints SKIP and passes, unless `WALLIMPACT_REQUIRE_OPENFOAM=1` (CI), where a
//! missing OpenFOAM is a failure.

mod openfoam_support;

#[test]
fn openfoam_dpm_case_serial_and_parallel() {
    openfoam_support::run_check(
        "openfoam_dpm_case_serial_and_parallel",
        "check_dpm.py",
        "openfoam-example/build/runs-dpm/*/log.*",
    );
}
