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
#define HGV_PLANT_SUBSTEPS 1 /* plant RK4 steps per controller period in the closed loop (model/interface.py) */

#define HGV_NU 3 /* deflections [rad] */
#define HGV_U_DELTA_X 0
#define HGV_U_DELTA_Y 1
#define HGV_U_DELTA_Z 2

#define HGV_ND 3 /* disturbance moments [N*m] */
#define HGV_MD_X 0
#define HGV_MD_Y 1
#define HGV_MD_Z 2

#define HGV_NP 23 /* plant parameters */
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
#define HGV_P_STATIC_SCALE_X 10 /* default 1.0, range [-10.0, 10.0]: multiplies the roll static derivative m_x^beta */
#define HGV_P_STATIC_SCALE_Y 11 /* default 1.0, range [-10.0, 10.0]: multiplies the yaw static derivative m_y^beta */
#define HGV_P_STATIC_SCALE_Z 12 /* default 1.0, range [-10.0, 10.0]: multiplies the pitch static derivative m_z^alpha */
#define HGV_P_DAMPING_SCALE_X 13 /* default 1.0, range [-10.0, 10.0]: multiplies the roll damping m_x^wx */
#define HGV_P_DAMPING_SCALE_Y 14 /* default 1.0, range [-10.0, 10.0]: multiplies the yaw damping m_y^wy */
#define HGV_P_DAMPING_SCALE_Z 15 /* default 1.0, range [-10.0, 10.0]: multiplies the pitch damping m_z^wz */
#define HGV_P_CONTROL_SCALE_X 16 /* default 1.0, range [-10.0, 10.0]: multiplies the roll row of the control matrix (m_x^dx, m_x^dy) */
#define HGV_P_CONTROL_SCALE_Y 17 /* default 1.0, range [-10.0, 10.0]: multiplies the yaw row of the control matrix (m_y^dy, m_y^dx) */
#define HGV_P_CONTROL_SCALE_Z 18 /* default 1.0, range [-10.0, 10.0]: multiplies the pitch control derivative m_z^dz */
#define HGV_P_CROSS_COUPLING_SCALE 19 /* default 1.0, range [-10.0, 10.0]: multiplies the roll-yaw cross terms m_x^wy, m_y^wx, m_x^dy, m_y^dx (a sign flip is allowed) */
#define HGV_P_AILERON_SCALE 20 /* default 1.0, range [-10.0, 10.0]: multiplies everything the aileron makes: its column of the control matrix (m_x^dx, m_y^dx) */
#define HGV_P_RUDDER_SCALE 21 /* default 1.0, range [-10.0, 10.0]: multiplies everything the rudder makes: its column of the control matrix (m_x^dy, m_y^dy) and its side force (c_z^dy) */
#define HGV_P_ELEVATOR_SCALE 22 /* default 1.0, range [-10.0, 10.0]: multiplies everything the elevator makes: its column of the control matrix (m_z^dz) */

/* Controller parameter vector (model/controller_params.py): offset, size, range, default. */
#define HGV_NCP 54
#define HGV_CP_PERIOD 0 /* size 1, [0.0001, 0.1] s: controller period T (paper: h = 0.02 s) */
#define HGV_CP_PERIOD_SIZE 1
#define HGV_CP_CMD_ACCEL 1 /* size 3, [0.0001, 10.0] rad/s^2: command-filter acceleration bound r per channel [gammaV, beta, alpha] (paper: r_gammaV = 5, r_alpha = 20 deg/s^2; r_beta not given, 20 deg/s^2) */
#define HGV_CP_CMD_ACCEL_SIZE 3
#define HGV_CP_CMD_H0 4 /* size 1, [0.0001, 1.0] s: filter factor h0 of Han's tracking differentiator (not given by the paper; h0 >= period; 2T: at h0 = T its acceleration chatters every period at the target, see docs/controller.md) */
#define HGV_CP_CMD_H0_SIZE 1
#define HGV_CP_CMD_GOVERNOR 5 /* size 2, [0.0, 1.0] -: authority-aware command filter (not in the paper): [onset, span]; while the reference is faster than the floor speed the filter brakes it with the weight clip((rho - onset) / span, 0, 1), rho the largest unsaturated deflection demand |u_cmd_i| / delta_max_i; span = 0: off, the paper's filter */
#define HGV_CP_CMD_GOVERNOR_SIZE 2
#define HGV_CP_CMD_GOVERNOR_FLOOR 7 /* size 1, [0.0, 1.0] rad/s: the authority-aware command filter's floor speed v0: it brakes no reference slower than this */
#define HGV_CP_CMD_GOVERNOR_FLOOR_SIZE 1
#define HGV_CP_CMD_GOVERNOR_SCALE 8 /* size 3, [0.1, 10.0] -: the authority-aware command filter's demand scale per deflection [x, y, z] (not in the paper): its demand is rho = max_i |u_cmd_i| / (scale_i * delta_max_i); 1: the vehicle's limits */
#define HGV_CP_CMD_GOVERNOR_SCALE_SIZE 3
#define HGV_CP_CMD_GOVERNOR_RELIEF 11 /* size 3, [0.0, 0.95] -: authority relief of the command filter (not in the paper), per channel [gammaV, beta, alpha]: at the governor's weight w a reference that speeds up does so at (1 - relief * w) times Han's acceleration; braking is untouched; 0: the paper's filter */
#define HGV_CP_CMD_GOVERNOR_RELIEF_SIZE 3
#define HGV_CP_K1_SMALL 14 /* size 3, [0.001, 100.0] 1/s: K1 while the NESO estimate is trusted */
#define HGV_CP_K1_SMALL_SIZE 3
#define HGV_CP_K1_LARGE 17 /* size 3, [0.001, 100.0] 1/s: K1 while it is not (and in plain backstepping) */
#define HGV_CP_K1_LARGE_SIZE 3
#define HGV_CP_K2_SMALL 20 /* size 3, [0.001, 100.0] 1/s: K2 while the NESO estimate is trusted */
#define HGV_CP_K2_SMALL_SIZE 3
#define HGV_CP_K2_LARGE 23 /* size 3, [0.001, 100.0] 1/s: K2 while it is not (and in plain backstepping) */
#define HGV_CP_K2_LARGE_SIZE 3
#define HGV_CP_PF_ZETA 26 /* size 3, [0.1, 10.0] -: pseudo-control filter damping ratio (eq. 36) */
#define HGV_CP_PF_ZETA_SIZE 3
#define HGV_CP_PF_OMEGA 29 /* size 3, [0.1, 200.0] rad/s: pseudo-control filter natural frequency (eq. 36) */
#define HGV_CP_PF_OMEGA_SIZE 3
#define HGV_CP_PF_RATE 32 /* size 3, [0.001, 100.0] rad/s^2: rate limits SR of the body-rate commands (eq. 36) */
#define HGV_CP_PF_RATE_SIZE 3
#define HGV_CP_PF_AMP 35 /* size 3, [0.001, 10.0] rad/s: amplitude limits SM of the body-rate commands (eq. 36) */
#define HGV_CP_PF_AMP_SIZE 3
#define HGV_CP_NESO1 38 /* size 4, [0.0, 1000000.0] -: NESO group 1 (attitude, eq. 44): [beta1, beta2, a, delta] */
#define HGV_CP_NESO1_SIZE 4
#define HGV_CP_NESO2 42 /* size 4, [0.0, 1000000.0] -: NESO group 2 (body rates, eq. 45): [beta3, beta4, a, delta] */
#define HGV_CP_NESO2_SIZE 4
#define HGV_CP_TH1 46 /* size 3, [0.0, 10.0] rad: thresholds Th1j on the attitude observation errors (eq. 51) */
#define HGV_CP_TH1_SIZE 3
#define HGV_CP_TH2 49 /* size 3, [0.0, 10.0] rad/s: thresholds Th2j on the rate observation errors (eq. 51) */
#define HGV_CP_TH2_SIZE 3
#define HGV_CP_WINDOW 52 /* size 1, [1.0, 10000.0] samples: sliding-window length N (integer; the paper leaves it open: see docs/controller.md) */
#define HGV_CP_WINDOW_SIZE 1
#define HGV_CP_USE_NESO 53 /* size 1, [0.0, 1.0] -: 1: NESO-assisted variable structure; 0: plain backstepping (large gains) */
#define HGV_CP_USE_NESO_SIZE 1
#define HGV_CP_DEFAULTS {0.02, 0.08726646259971647, 0.3490658503988659, 0.3490658503988659, 0.04, 0.8, 0.0, 0.1, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.5, 1.5, 1.5, 1.0, 1.0, 1.0, 5.0, 5.0, 5.0, 1.0, 1.0, 1.0, 5.0, 5.0, 5.0, 0.5, 0.5, 2.0, 0.3, 0.1, 0.5, 30.0, 50.0, 0.75, 0.00015, 100.0, 500.0, 0.65, 0.015, 0.001, 0.001, 0.001, 0.005, 0.005, 0.005, 20.0, 1.0}

/* Codes of hgv_param_check (0: valid; k: condition k violated, the first one). */
#define HGV_NPC 70
/*   1: period_s: 0.0001 <= period_s <= 0.1 [s] */
/*   2: cmd_accel_rad_s2[0]: 0.0001 <= cmd_accel_rad_s2[0] <= 10 [rad/s^2] */
/*   3: cmd_accel_rad_s2[1]: 0.0001 <= cmd_accel_rad_s2[1] <= 10 [rad/s^2] */
/*   4: cmd_accel_rad_s2[2]: 0.0001 <= cmd_accel_rad_s2[2] <= 10 [rad/s^2] */
/*   5: cmd_h0_s: 0.0001 <= cmd_h0_s <= 1 [s] */
/*   6: cmd_governor[0]: 0 <= cmd_governor[0] <= 1 [-] */
/*   7: cmd_governor[1]: 0 <= cmd_governor[1] <= 1 [-] */
/*   8: cmd_governor_floor_rad_s: 0 <= cmd_governor_floor_rad_s <= 1 [rad/s] */
/*   9: cmd_governor_scale[0]: 0.1 <= cmd_governor_scale[0] <= 10 [-] */
/*  10: cmd_governor_scale[1]: 0.1 <= cmd_governor_scale[1] <= 10 [-] */
/*  11: cmd_governor_scale[2]: 0.1 <= cmd_governor_scale[2] <= 10 [-] */
/*  12: cmd_governor_relief[0]: 0 <= cmd_governor_relief[0] <= 0.95 [-] */
/*  13: cmd_governor_relief[1]: 0 <= cmd_governor_relief[1] <= 0.95 [-] */
/*  14: cmd_governor_relief[2]: 0 <= cmd_governor_relief[2] <= 0.95 [-] */
/*  15: k1_small_per_s[0]: 0.001 <= k1_small_per_s[0] <= 100 [1/s] */
/*  16: k1_small_per_s[1]: 0.001 <= k1_small_per_s[1] <= 100 [1/s] */
/*  17: k1_small_per_s[2]: 0.001 <= k1_small_per_s[2] <= 100 [1/s] */
/*  18: k1_large_per_s[0]: 0.001 <= k1_large_per_s[0] <= 100 [1/s] */
/*  19: k1_large_per_s[1]: 0.001 <= k1_large_per_s[1] <= 100 [1/s] */
/*  20: k1_large_per_s[2]: 0.001 <= k1_large_per_s[2] <= 100 [1/s] */
/*  21: k2_small_per_s[0]: 0.001 <= k2_small_per_s[0] <= 100 [1/s] */
/*  22: k2_small_per_s[1]: 0.001 <= k2_small_per_s[1] <= 100 [1/s] */
/*  23: k2_small_per_s[2]: 0.001 <= k2_small_per_s[2] <= 100 [1/s] */
/*  24: k2_large_per_s[0]: 0.001 <= k2_large_per_s[0] <= 100 [1/s] */
/*  25: k2_large_per_s[1]: 0.001 <= k2_large_per_s[1] <= 100 [1/s] */
/*  26: k2_large_per_s[2]: 0.001 <= k2_large_per_s[2] <= 100 [1/s] */
/*  27: pf_zeta[0]: 0.1 <= pf_zeta[0] <= 10 [-] */
/*  28: pf_zeta[1]: 0.1 <= pf_zeta[1] <= 10 [-] */
/*  29: pf_zeta[2]: 0.1 <= pf_zeta[2] <= 10 [-] */
/*  30: pf_omega_rad_s[0]: 0.1 <= pf_omega_rad_s[0] <= 200 [rad/s] */
/*  31: pf_omega_rad_s[1]: 0.1 <= pf_omega_rad_s[1] <= 200 [rad/s] */
/*  32: pf_omega_rad_s[2]: 0.1 <= pf_omega_rad_s[2] <= 200 [rad/s] */
/*  33: pf_rate_rad_s2[0]: 0.001 <= pf_rate_rad_s2[0] <= 100 [rad/s^2] */
/*  34: pf_rate_rad_s2[1]: 0.001 <= pf_rate_rad_s2[1] <= 100 [rad/s^2] */
/*  35: pf_rate_rad_s2[2]: 0.001 <= pf_rate_rad_s2[2] <= 100 [rad/s^2] */
/*  36: pf_amp_rad_s[0]: 0.001 <= pf_amp_rad_s[0] <= 10 [rad/s] */
/*  37: pf_amp_rad_s[1]: 0.001 <= pf_amp_rad_s[1] <= 10 [rad/s] */
/*  38: pf_amp_rad_s[2]: 0.001 <= pf_amp_rad_s[2] <= 10 [rad/s] */
/*  39: neso1[0]: 0 <= neso1[0] <= 1e+06 [-] */
/*  40: neso1[1]: 0 <= neso1[1] <= 1e+06 [-] */
/*  41: neso1[2]: 0 <= neso1[2] <= 1e+06 [-] */
/*  42: neso1[3]: 0 <= neso1[3] <= 1e+06 [-] */
/*  43: neso2[0]: 0 <= neso2[0] <= 1e+06 [-] */
/*  44: neso2[1]: 0 <= neso2[1] <= 1e+06 [-] */
/*  45: neso2[2]: 0 <= neso2[2] <= 1e+06 [-] */
/*  46: neso2[3]: 0 <= neso2[3] <= 1e+06 [-] */
/*  47: th1_rad[0]: 0 <= th1_rad[0] <= 10 [rad] */
/*  48: th1_rad[1]: 0 <= th1_rad[1] <= 10 [rad] */
/*  49: th1_rad[2]: 0 <= th1_rad[2] <= 10 [rad] */
/*  50: th2_rad_s[0]: 0 <= th2_rad_s[0] <= 10 [rad/s] */
/*  51: th2_rad_s[1]: 0 <= th2_rad_s[1] <= 10 [rad/s] */
/*  52: th2_rad_s[2]: 0 <= th2_rad_s[2] <= 10 [rad/s] */
/*  53: window_samples: 1 <= window_samples <= 10000 [samples] */
/*  54: use_neso: 0 <= use_neso <= 1 [-] */
/*  55: cmd_h0_s: cmd_h0_s >= period_s (Han's tracking differentiator needs h0 >= h) */
/*  56: window_samples: window_samples is an integer */
/*  57: use_neso: use_neso is 0 or 1 */
/*  58: neso1 gain beta1: beta1 > 0 */
/*  59: neso1 gain beta2: beta2 > 0 */
/*  60: neso1 exponent a: 0 < a < 1 */
/*  61: neso1 delta: delta > 0 */
/*  62: neso2 gain beta1: beta1 > 0 */
/*  63: neso2 gain beta2: beta2 > 0 */
/*  64: neso2 exponent a: 0 < a < 1 */
/*  65: neso2 delta: delta > 0 */
/*  66: neso1 observer sub-step: |lambda| * period / 1 <= 2, lambda the fastest mode of the linear zone, s^2 + beta1 s + beta2 / delta^(1 - a) (RK4 stability) */
/*  67: neso2 observer sub-step: |lambda| * period / 2 <= 2, lambda the fastest mode of the linear zone, s^2 + beta1 s + beta2 / delta^(1 - a) (RK4 stability) */
/*  68: pf_omega_rad_s[0] filter sub-step: |lambda| * period / 1 <= 2, lambda the fastest mode of s^2 + 2 zeta omega s + omega^2 (RK4 stability) */
/*  69: pf_omega_rad_s[1] filter sub-step: |lambda| * period / 1 <= 2, lambda the fastest mode of s^2 + 2 zeta omega s + omega^2 (RK4 stability) */
/*  70: pf_omega_rad_s[2] filter sub-step: |lambda| * period / 1 <= 2, lambda the fastest mode of s^2 + 2 zeta omega s + omega^2 (RK4 stability) */

/* Bits of hgv_input_check's mask: input i outside [lo, hi] or not finite. */
#define HGV_NINPUT 11
#define HGV_IN_ATTITUDE_GAMMAV 0 /* [-12.566370614359172, 12.566370614359172] */
#define HGV_IN_ATTITUDE_BETA 1 /* [-1.5707953267948966, 1.5707953267948966] */
#define HGV_IN_ATTITUDE_ALPHA 2 /* [-1.5707953267948966, 1.5707953267948966] */
#define HGV_IN_RATES_WX1 3 /* [-20.0, 20.0] */
#define HGV_IN_RATES_WY1 4 /* [-20.0, 20.0] */
#define HGV_IN_RATES_WZ1 5 /* [-20.0, 20.0] */
#define HGV_IN_FLIGHT_ALTITUDE 6 /* [0.0, 85999.0] */
#define HGV_IN_FLIGHT_SPEED 7 /* [1.0, 10000.0] */
#define HGV_IN_COMMAND_GAMMAV 8 /* [-12.566370614359172, 12.566370614359172] */
#define HGV_IN_COMMAND_BETA 9 /* [-1.5707953267948966, 1.5707953267948966] */
#define HGV_IN_COMMAND_ALPHA 10 /* [-1.5707953267948966, 1.5707953267948966] */

/* Controller state and telemetry (model/layout.py). */
#define HGV_NCS 61
#define HGV_CS_TD_X 0
#define HGV_CS_TD_V 3
#define HGV_CS_PF_Q1 6
#define HGV_CS_PF_Q2 9
#define HGV_CS_GAMMA1 12
#define HGV_CS_Z1 15
#define HGV_CS_Z2 18
#define HGV_CS_Z3 21
#define HGV_CS_Z4 24
#define HGV_CS_BELOW 27
#define HGV_CS_Y_PREV 33
#define HGV_CS_KNOWN_PREV 39
#define HGV_CS_DELTA_PREV 45
#define HGV_CS_X2C_PREV 48
#define HGV_CS_FORCING_PREV 51
#define HGV_CS_TD_V_PREV 54
#define HGV_CS_TRUSTED1_PREV 57
#define HGV_CS_STARTED 60
#define HGV_NTELEMETRY 60
#define HGV_TM_X1R 0 /* size 3 */
#define HGV_TM_X1R_DOT 3 /* size 3 */
#define HGV_TM_X2C 6 /* size 3 */
#define HGV_TM_X2R 9 /* size 3 */
#define HGV_TM_X2R_DOT 12 /* size 3 */
#define HGV_TM_D1_HAT 15 /* size 3 */
#define HGV_TM_D2_HAT 18 /* size 3 */
#define HGV_TM_D1_USED 21 /* size 3 */
#define HGV_TM_D2_USED 24 /* size 3 */
#define HGV_TM_MODE 27 /* size 6 */
#define HGV_TM_E1 33 /* size 3 */
#define HGV_TM_E1_CORRECTED 36 /* size 3 */
#define HGV_TM_E2 39 /* size 3 */
#define HGV_TM_GAMMA1 42 /* size 3 */
#define HGV_TM_OBS_ERROR 45 /* size 6 */
#define HGV_TM_DELTA_CMD 51 /* size 3 */
#define HGV_TM_K1 54 /* size 3 */
#define HGV_TM_K2 57 /* size 3 */

#endif /* HGV_LAYOUT_H */
