/* hgv_layout.h: vector layouts of the HGV model (written by codegen.generate from
 * model/layout.py; do not edit by hand). Units SI, angles rad. */
#ifndef HGV_LAYOUT_H
#define HGV_LAYOUT_H

#define HGV_NX 12 /* plant state */
#define HGV_X_H 0 /* [m] */
#define HGV_X_V 1 /* [m/s] */
#define HGV_X_THETA 2 /* [rad] */
#define HGV_X_SIGMA 3 /* [rad] */
#define HGV_X_LAMBDA 4 /* [rad] */
#define HGV_X_PHI 5 /* [rad] */
#define HGV_X_GAMMAV 6 /* [rad] */
#define HGV_X_BETA 7 /* [rad] */
#define HGV_X_ALPHA 8 /* [rad] */
#define HGV_X_WX1 9 /* [rad/s] */
#define HGV_X_WY1 10 /* [rad/s] */
#define HGV_X_WZ1 11 /* [rad/s] */

#define HGV_NU 3 /* deflections [rad] */
#define HGV_U_DELTA_X 0
#define HGV_U_DELTA_Y 1
#define HGV_U_DELTA_Z 2

#define HGV_ND 3 /* disturbance moments [N*m] */
#define HGV_MD_X 0
#define HGV_MD_Y 1
#define HGV_MD_Z 2

#define HGV_NP 10 /* plant parameters */
#define HGV_P_INERTIA_SCALE_X 0 /* default 1.0, range [0.1, 10.0]: multiplies Jx1 */
#define HGV_P_INERTIA_SCALE_Y 1 /* default 1.0, range [0.1, 10.0]: multiplies Jy1 */
#define HGV_P_INERTIA_SCALE_Z 2 /* default 1.0, range [0.1, 10.0]: multiplies Jz1 */
#define HGV_P_MASS_SCALE 3 /* default 1.0, range [0.1, 10.0]: multiplies the mass */
#define HGV_P_DENSITY_SCALE 4 /* default 1.0, range [0.0, 10.0]: multiplies the US76 density (0 switches all aerodynamics off) */
#define HGV_P_LIFT_SCALE 5 /* default 1.0, range [0.0, 10.0]: multiplies CL */
#define HGV_P_DRAG_SCALE 6 /* default 1.0, range [0.0, 10.0]: multiplies CD */
#define HGV_P_MOMENT_SCALE 7 /* default 1.0, range [0.0, 10.0]: multiplies the static and damping moment and side-force coefficients */
#define HGV_P_CONTROL_SCALE 8 /* default 1.0, range [0.0, 10.0]: multiplies the six control-derivative tables (on top of the vehicle's factor) */
#define HGV_P_EARTH_RATE 9 /* default 0.0, range [-0.001, 0.001]: Earth rotation rate [rad/s]; 7.292115e-5 for the rotating Earth, 0 non-rotating */

#endif /* HGV_LAYOUT_H */
