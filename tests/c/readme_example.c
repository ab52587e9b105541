/* The README's C example, compiled and run by tests/c_abi.rs so that it cannot rot. */
#include "wallimpact.h"
#include <stdio.h>

int main(void) {
    WiModel *m = wi_model_closed_form();                 /* or wi_model_from_table("tables/table1-elastic.json") */
    double v[3] = {8.0, 0.0, -6.0}, omega[3] = {0.0, 2e4, 0.0}, n[3] = {0.0, 0.0, 1.0};   /* n: into the fluid */
    WiImpact imp;
    WiDetachment d;
    int32_t s = wi_impact_frame(v, omega, n, &imp);
    if (s <= WI_CLAMPED) s = wi_detachment(m, imp.speed_m_s, imp.angle_rad, imp.spin_y_rad_s, &d);
    if (s > WI_CLAMPED) { fprintf(stderr, "wallimpact: %s\n", wi_last_error()); return 1; }
    printf("speed %.1f m/s, angle %.1f deg: %.3f of the API detaches (%.3f to the wall)\n",
           imp.speed_m_s, imp.angle_rad * 57.29577951308232, d.fraction, d.deposited);
    wi_model_free(m);
    return 0;
}
