/* The README's C example, compiled and run by tests/c_abi.rs so that it cannot rot (and kept equal to the README). */
#include "wallimpact.h"
#include <stdio.h>

int main(void) {
    /* The recommended model (docs/guide.md): the default DEM table, η once the API layer has settled */
    WiModel *m = wi_model_from_table("tables/table1-elastic.json");   /* or wi_model_closed_form(): the paper's */
    if (!m) { fprintf(stderr, "wallimpact: %s\n", wi_last_error()); return 1; }
    double remaining = 1.0, history = 0.0;               /* what a tracker keeps per carrier: 1, 0 = fresh */
    double v[3] = {8.0, 0.0, -6.0}, omega[3] = {0.0, 2e4, 0.0}, n[3] = {0.0, 0.0, 1.0};   /* n: into the fluid */
    for (int hit = 0; hit < 2; hit++) {                  /* the same carrier hits the wall twice */
        WiImpact imp;
        WiResult r;
        int32_t s = wi_impact_frame(v, omega, n, &imp);
        WiQuery q = {imp.speed_m_s, imp.angle_rad, imp.spin_y_rad_s, remaining,
                     0.0 /* carrier diameter [m]: 0 = the model's own */, history};
        if (s <= WI_CLAMPED) s = wi_evaluate(m, &q, &r);
        if (s > WI_CLAMPED) { fprintf(stderr, "wallimpact: %s\n", wi_last_error()); return 1; }
        printf("speed %.1f m/s, angle %.1f deg: %.3f of the API detaches (%.3f to the wall), %.3f of the load left\n",
               imp.speed_m_s, imp.angle_rad * 57.29577951308232, r.fraction, r.deposited, r.remaining_after);
        remaining = r.remaining_after;                   /* both go to this carrier's next impact */
        history = r.history_after;
    }
    wi_model_free(m);
    return 0;
}
