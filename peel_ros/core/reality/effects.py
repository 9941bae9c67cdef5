"""The reality's own unmodelled effects, each in forms other than the diagnosis library's, with physically
motivated ranges. Written from their physics, not from the library (which this module never imports).

Every form belongs to a family (what the diagnosis should name) and a stage (where the gap should show), and
to one of twenty-two splits: ``calibration`` forms may be used to set the diagnosis' thresholds, ``heldout`` forms
never are (the validation reports them in a separate table), ``fresh`` forms were written after the
library's latest forms (some of which were added after looking at held-out failures), so that no decision of
the diagnosis' design has seen them, and ``fresh2`` forms were written after the actuation stage's
form-residual rule (itself written after looking at held-out and fresh failures), before any diagnosis ran on
them; ``fresh3`` forms likewise after the third round, ``fresh4`` forms after the fourth, ``fresh5`` forms
after the fifth, ``fresh6`` forms after the sixth, ``fresh7`` forms after fresh6, ``fresh8`` forms after
fresh7, ``fresh9`` forms after fresh8, ``fresh10`` forms after fresh9, ``fresh11`` forms after fresh10,
``fresh12`` forms after fresh11, ``fresh13`` forms after fresh12, ``fresh14`` forms after fresh13, ``fresh15``
forms after fresh14, ``fresh16`` forms after fresh15, ``fresh17`` forms after fresh16, ``fresh18`` forms after
fresh17, ``fresh19`` forms after fresh18 and ``fresh20`` forms after fresh19, blind to the diagnosis' code.

Ranges (drawn uniformly) and why:

actuation (joints 1-3 and joint 4 drawn separately; the plate follows the actuated joints)
  servo2_resonant   H = w_n^2 / (s^2 + 2 zeta w_n s + w_n^2), f_n 12-30 Hz, zeta 0.25-0.6: a position loop
                    on a compliant transmission; zeta < 0.7 gives the resonant peak (up to +60 % at w = w_n)
  slew_limited      first-order loop (tau 1.5-4 ms) whose joint speed saturates at v_max (joint 4:
                    10-20 rad/s, i.e. 0.6-1.3 x the fastest commanded Theta rate; joints 1-3: 2-4 rad/s):
                    amplitude-dependent, not linear
  lag3              H = 1 / (1 + s tau)^3, tau 1-3 ms per group (a cascade: current, velocity, filter)
  delay_jitter      q(t) = q_cmd(t - d(t)), d = d0 (5-30 ms) + a smooth random jitter (SD 1-3 ms,
                    2-6 Hz): bus/servo-cycle latency that wanders
adhesion (pull per tile, tile weight m g = 2.57 mN; applied per contact point)
  adhesion_exp      F0 exp(-h / lambda) at a gap h (full F0 while touching), F0 0.3-3 x m g,
                    lambda 0.05-0.3 mm (a moist, sticky food surface)
  adhesion_breakoff constant F0 (0.3-3 x m g) while the gap is below a break-off distance 0.05-0.4 mm
plate_compliance (invisible to the encoders)
  torsion_kv        torsional mode of bar + plate driven through a Kelvin-Voigt coupling:
                    phi'' + 2 zeta w_c phi' + w_c^2 phi = -Theta_joint'', Theta_plate = Theta_joint + phi;
                    f_c 18-35 Hz, zeta 0.02-0.3 (the library fixes another transfer function and zeta)
  bar_bending       vertical bending mode of the bar, tip deflection u:
                    u'' + 2 zeta w_b u' + w_b^2 u = -(e Theta'' + s X''), the plate rises by u and pitches by
                    -1.5 u / L_bar; f_b 18-35 Hz, zeta 0.02-0.08, e 3-10 mm (lateral offset of the plate's
                    and object's centre of mass from the bar axis), s 0.05-0.15 (bar misalignment 3-9 deg)
friction (eq. 2 replaced)
  stribeck_lorentz  mu_k(v) = mu_k + (mu_s - mu_k) / (1 + (v / v_s)^2), v_s 5-40 mm/s
  log_strengthening mu_k(v) = mu_k (1 + beta ln(1 + v / v_ref)), beta 0.03-0.10, v_ref 1 mm/s
                    (rate strengthening of soft materials; +20-70 % at 0.3 m/s)
  load_dependent_mu mu_s, mu_k x (N / N0)^-gamma, N0 the resting load, gamma 0.1-0.3 (Hertzian contact of a
                    soft body: friction ~ area ~ N^(2/3)), clipped to x0.5-2
air_drag
  squeeze_film      air squeezed between sheet and plate: -c (h_ref / h)^3 v_n, h >= 0.05 mm, c 2-10 mN s/m
                    per tile at h_ref = 0.2 mm (3 pi mu R^4 / (2 h^3) for a tile-sized film gives ~10 mN s/m)
sensing (the vision pose)
  frame_latency     frames at 50/60/90/120 fps, stamped latency 10-50 ms late with a per-frame jitter of
                    SD 1-4 ms (processing time varies)
  rolling_shutter   rows read out over 8-25 ms along the plate's y, each tile seen at its row's time, the
                    frame stamped at its first row plus a latency of 0-20 ms
fresh (written after the library's adhesion load form, squeeze-film form and signed camera offset)
  backlash_lag      first-order loop (tau 2-6 ms) followed by a play of width b x the joint's commanded
                    amplitude, b 0.03-0.12 (worn gears; describing function: amplitude and phase both fall)
  adhesion_meniscus a capillary meniscus: F0 (1 - h / h_r) for h < h_r (full F0 while touching), F0 0.3-3 x m g,
                    rupture distance h_r 0.1-0.5 mm
  stribeck_exp      mu_k(v) = mu_k + (mu_s - mu_k) exp(-(v / v_s)^delta), v_s 3-30 mm/s, delta 0.5-2
                    (Armstrong-Helouvry's generalised Stribeck curve)
  motion_blur       40 or 60 fps (the diagnosis needs >= 30 frames in its 0.9 s window), exposure 4-16 ms: the
                    pose is that of the tiles averaged over the exposure, stamped at its start + 0-30 ms
  lighter_sheet     (outside) mass x 0.6-0.8
fresh2 (written after the actuation stage's form-residual rule)
  zoh_lag           the command reaches the servo through a zero-order hold at an update rate of 100-250 Hz
                    (a fieldbus or a vendor's external-control interface), then a first-order loop, tau 1-4 ms:
                    the hold adds a staircase and a mean delay of half an update period
  adhesion_power    a pull that falls off as a power of the gap: F0 / (1 + h / lambda)^2 (full F0 while
                    touching, cut at h = 20 lambda), F0 0.3-3 x m g, lambda 0.02-0.1 mm: a long tail, unlike
                    the exponential, the step and the meniscus
  anisotropic_mu    a plate machined or brushed along the bar: mu_s, mu_k x (1 - a cos 2 phi), phi the angle of
                    the friction force to the plate's x (the bar), a 0.15-0.4 (grooves: friction along them is
                    lower, across them higher)
  torsion_offset    the torsional mode of bar + plate, its plate's centre of mass off the bar's axis by e, so the
                    linear acceleration drives it too: phi'' + 2 zeta w_c phi' + w_c^2 phi = -(Theta_joint''
                    + (e / r_g^2) X''), Theta_plate = Theta_joint + phi (the library's compliance is driven by
                    Theta'' alone, its bending mode by X'' alone); f_c 18-35 Hz, zeta 0.03-0.2, e 2-8 mm,
                    r_g 30-40 mm (radius of gyration of the plate about the bar)
  frame_drops       a camera over a lossy link: 60 fps, each frame lost with probability 0.05-0.2, the rest
                    stamped on arrival: 5-35 ms latency + an exponential transport time of mean 1-5 ms
                    (queueing), reordered by stamp
  stiffer_sheet     (outside) k_b x 2-3 (a thicker or colder slice)
fresh3 (written after the validation cache's keys and the figures' intervals, before any diagnosis ran on them;
aimed at how a real arm takes external commands and at servos with a non-smooth response)
  foh_lag           set-points at an update rate of 100-250 Hz, each reached by a linear ramp over the next
                    period (a driver interpolating its set-points: UR's servoj, most fieldbus drives), then a
                    first-order loop, tau 1-4 ms: the interpolation delays by one period and low-passes by
                    sinc^2(w T / 2); the joint velocity jumps at every update
  deadband_servo    a velocity loop that does not act inside a dead band: q' = (e - d sgn e) / tau for |e| > d,
                    else 0, e = q_cmd - q; tau 1.5-4 ms, d 1-5 % of the joint's commanded amplitude (static
                    friction the loop's integrator does not overcome)
  stepper_servo2    an open-loop stepper: the command rounded to microsteps of 0.5-3 % of the joint's commanded
                    amplitude, the rotor following each step as a second-order mode, f_n 60-150 Hz,
                    zeta 0.1-0.3 (the detent stiffness against the rotor and load inertia)
fresh4 (written after the fourth round (an object gap put on a shaken plate), before any diagnosis ran on them;
servos that shake the plate: the joint's motion is not a sinusoid, at frequencies set by the joint's own angle or
its encoder's counts)
  cogging_servo     a position loop (v_ref = e / tau, tau 1-4 ms) around a velocity loop of bandwidth f_v 300-800 Hz
                    (industrial drives' tuned velocity loops), the motor's cogging a torque periodic in its angle:
                    q'' = w_v (v_ref - q') + a_c sin(N G q + phase). N detents per motor revolution 6, 12 or 18
                    (LCM of slots and poles of 3/2, 6/4, 9/6 windings), gearbox ratio G 50-120 (joints 1-3) and
                    20-50 (joint 4, whose 35 rad/s limit keeps the motor below ~17 krpm): the ripple is at
                    N G |q'| rad/s (up to ~2.6 kHz), sweeping through zero at each reversal. a_c, the torque over the
                    joint's inertia: cogging 1-5 % of the motor's rated torque (slotted iron-core motors), the
                    same fraction at the joint (the gear multiplies torque and inertia alike), times the joint's rated
                    acceleration, a third of its peak limit (config/arm.yaml: 600 and 6000 rad/s^2): 2-10 rad/s^2
                    (joints 1-3), 20-100 rad/s^2 (joint 4), i.e. 1-30 % of joint 4's commanded acceleration (2-50 %
                    on joints 1-3). The position ripple it leaves is about a_c tau / w_v at most (0.002-0.3 % of the
                    amplitude): a ripple drawn as 0.3-2 % of the amplitude would need a cogging of 10 % to several
                    times the rated torque
  gear_mesh_mode    a first-order loop (tau 1-4 ms) closed on the motor, then the output gear's tooth mesh: a
                    transmission error e sin(Z q + phase), Z 40-120 teeth, e 10-100 urad (0.6-2 um at the pitch
                    circle, radius 20-60 mm at module 1 mm: the loaded error of precision spur gears, ISO 1328 grades
                    5-8, is of the order of 1-5 um peak to peak at the mesh frequency), and the load behind it through
                    a lightly damped structural mode, f_n 60-200 Hz, zeta 0.02-0.1 (shaft and mesh stiffness against
                    the load; metal structures 1-10 % of critical). The mesh at Z |q'| rad/s (joint 4: up to ~350 Hz)
                    sweeps through the mode in each half period; the loop, closed on the motor, corrects none of it
  encoder_quantized_servo  a digital PI position loop on a coarse encoder: every 1/f_s (servo rate 1-4 kHz) it reads
                    the joint to a count (quantum 0.5-2 % of the joint's commanded amplitude: on joint 4, 8-12 deg,
                    a 10.5-13 bit encoder per revolution, e.g. the 12-bit magnetic encoder on a smart servo's output;
                    joints 1-3 need 14-17 bit for the same), v_ref = (e + int e dt / T_i) / tau held to the next
                    sample, tau 2-5 ms (a coarse encoder's loop is tuned soft), T_i 5-15 tau (closed-loop peak
                    1.05-1.25), a velocity loop of bandwidth 150-400 Hz (kept low: a count's step in the error asks
                    for an acceleration of w_v quantum / tau, at most ~5000 rad/s^2 on joint 4, within its 6000). The
                    output hunts: at rest it dithers on the count boundary nearest the command; moving, each count
                    jolts the velocity loop
fresh5 (written after the fifth round (the object stage driven by the measured plate beyond its sinusoid), before
any diagnosis ran on them; servos whose error is not a lag, and plate compliances in modes the library has not)
  feedforward_servo a position loop with velocity feed-forward: v_ref = k_ff x' + (x - q) / tau, a velocity loop of
                    bandwidth f_v: H = w_v (k_ff s + 1 / tau) / (s^2 + w_v s + w_v / tau); k_ff 0.8-1.2 (a hand-set
                    feed-forward gain, drives' default 100 %, retuned by +-20 % for a load), tau 2-6 ms (with
                    feed-forward the position gain is kept low), f_v 150-500 Hz: k_ff < 1 lags by about
                    (1 - k_ff) w tau, k_ff > 1 leads (no other form leads)
  friction_comp_servo  the cascade of cogging_servo (tau 1-4 ms, f_v 300-800 Hz) against the joint's Coulomb
                    friction a_f sgn(q') (sticking at q' = 0 while the loop's drive is below a_f), with a friction
                    feed-forward k a_f sgn(x') on the commanded velocity's sign, mis-set: k 0.5-1.5 (gear friction
                    changes by +-50 % with temperature and load, the compensation is tuned once). a_f 5-15 % of the
                    joint's rated acceleration (a third of its peak, config/arm.yaml): 10-30 rad/s^2 (joints 1-3),
                    100-300 rad/s^2 (joint 4) (Coulomb friction of harmonic and planetary gearboxes, 5-15 % of their
                    rated torque). Moving at a constant speed it leaves a position error (1 - k) a_f tau / w_v; the
                    friction flips at the joint's reversal, the compensation at the command's, one lag earlier: a
                    glitch at each reversal (a 'quadrant glitch'), up to 2 a_f tau / w_v: 0.03-0.9 % of joint 4's
                    amplitude
  bar_coupled_modes the bar's bending (tip deflection u) and torsion (phi) together, coupled by the plate's centre of
                    mass off the bar axis by e (the mass matrix m [[1, e], [e, r_g^2]]): M y'' + C y' + K y =
                    -M (s X'', Theta''), y = (u, phi), K = m diag(w_b^2, r_g^2 w_t^2), C = m diag(2 zeta_b w_b,
                    r_g^2 2 zeta_t w_t); the plate rises by u, pitches by -1.5 u / L_bar and twists by phi. Uncoupled
                    f_b, f_t 18-35 Hz each (the ranges of bar_bending and torsion_kv: a 0.5 m bar of 15-25 mm section
                    with a 100 mm plate), zeta_b 0.02-0.08, zeta_t 0.02-0.1 (metal structures), e 2-8 mm, r_g 30-40
                    mm, s 0.05-0.15 (as torsion_offset and bar_bending). Two modes at once, each in the other's
                    motion (the library has one mode, driven by Theta'' or by X'')
  plate_rocking     the plate rocking on its hub about y (the bracket's tilting compliance, not the bar's): beta'' +
                    2 zeta w_r beta' + w_r^2 beta = -(h / r_y^2) X'', h 5-15 mm (the centre of mass of plate and
                    object above the hub's rocking axis: plate thickness, object, the hub's height), r_y 25-35 mm
                    (radius of gyration of the 100 mm plate with its load about that axis; 100 / sqrt 12 = 29 mm for
                    the bare plate), f_r 25-60 Hz (a short bracket is stiffer than the 0.5 m bar), zeta 0.02-0.1:
                    a pitch, no heave, driven by the linear acceleration (bar_bending pitches with the heave;
                    joint 4's Theta'' moves no mass about y)
fresh6 (written after the sixth round, by an author who had not seen the diagnosis' servo or fit code, before any
diagnosis ran on them; servo structures the file had not (a PID on the joint's torque, a compliant gear behind a loop
closed on the motor), an adhesion with a memory, a tracking filter in the camera's pipeline and a sheet that is not
isotropic)
  pid_torque_servo  a position PID on the joint's torque, no velocity loop (smart servos, ros2_control's effort-
                    interface PID): q'' = k_p e + k_i int e dt + k_d d, e = x - q, the derivative taken of the error
                    (not of the measurement: the command's rate passes through k_d, a zero, i.e. a phase lead) and
                    low-passed, T_f d' + d = e'. Gains per unit joint inertia from the PD part's natural frequency and
                    damping: k_p = w_c^2, k_d = 2 zeta w_c, k_i = k_p w_c / n_i (integral time T_i = n_i / w_c), T_f =
                    1 / (n_f w_c). H = C / (s^2 + C), C = k_p + k_i / s + k_d s / (1 + s T_f): a type-3 loop (no error
                    to a step, ramp or parabola) that overshoots: at the motion's 8-14 Hz |H| 1.02-1.5, -16..+3 deg
                    (joints 1-3) and 1.00-1.25, -5..+3 deg (joint 4), leading where the integral's lag is small.
                    f_c 20-40 Hz (joints 1-3, the links' inertia) and 30-60 Hz (joint 4, a light plate), zeta 0.6-1.0
                    (tuned from a small overshoot of the PD part to critical), n_i 3-10 (an integral slow against the
                    PD, as hand tuning leaves it), n_f 5-10 (the derivative's filter at 5-10 w_c, the usual N of
                    industrial PIDs); over the whole range the closed loop's poles keep a relative damping >= 0.5
  two_mass_servo    a motor-side cascade (v_ref = (x - q_m) / tau, torque J_hat w_v (v_ref - q_m'), J_hat the drive's
                    tuned total inertia J_m + J_l) on a motor whose gear is a spring and a damper to the load, the
                    joint state read by the output-side encoder (dual-encoder joints report the load): q_m'' = (1 + r)
                    w_v (v_ref - q_m') - r (w_a^2 (q_m - q_l) + 2 zeta_g w_a (q_m' - q_l')), q_l'' = w_a^2 (q_m - q_l) +
                    2 zeta_g w_a (q_m' - q_l'), r = J_l / J_m, w_a = sqrt(k_g / J_l) the load's frequency on a locked
                    motor (the motor's anti-resonance; the free resonance at w_a sqrt(1 + r)). The loop corrects the
                    motor, not the load's lag or overshoot behind the gear; the load rings at the coupled resonance at
                    each start. f_a 25-50 Hz on joints 1-3 (0.1-0.5 kg m^2 of arm on a cup-type harmonic drive of
                    ~1e4 N m/rad), 50-150 Hz on joint 4 (bar and plate, ~1.3e-4 kg m^2, on a timing belt or a small
                    harmonic drive with its coupling, 10-100 N m/rad), r 0.5-3 (the motor's inertia through the gear
                    against the load's: drives are sized near 1), zeta_g 0.02-0.1 (a gear's or belt's structural
                    damping), tau 3-6 ms (a compliant joint's position gain kept low), f_v 30-80 Hz (joints 1-3) and
                    60-150 Hz (joint 4): near or below the resonance, where a motor-side velocity loop on a compliant
                    joint is tuned (the closed loop's relative damping >= 0.05 over the range). At 8-14 Hz |H| 1.02-1.6
                    (joints 1-3) and 0.93-1.09 (joint 4), -9..-35 deg; over the rigid cascade's the gear adds up to
                    +48 % on joints 1-3 and +9 % on joint 4
  adhesion_dwell    a bond that ages with contact time (the pull of a moist, soft surface grows as it wets the plate
                    and creeps into its roughness: contact aging, the dwell-time dependence of tack): at each contact
                    point a bond strength b, b' = (1 - b) / tau_d while touching, held while the point is lifted by
                    less than h_b, 0 (broken) from a gap h_b on; the pull F0 b per tile (a quarter at each point).
                    F0 0.3-3 x m g (as the other adhesion forms), tau_d 20-200 ms (the fast retardation times of a
                    soft cheese's creep; one period of the motion is 70-125 ms, so a contact reaches 5-99 % of F0 in
                    one cycle: the pull depends on the gait, full while the sheet slides, small while it runs), h_b
                    0.05-0.3 mm (the bond's liquid bridge and fibrils rupture, as adhesion_breakoff's 0.05-0.4 mm)
  kalman_tracker    the pose (x, y, yaw) from a constant-velocity Kalman tracker in the vision pipeline, in steady
                    state an alpha-beta filter: predicted p = x_k-1 + T v_k-1, x_k = p + alpha (z_k - p), v_k = v_k-1 +
                    (beta / T) (z_k - p), T = 1 / fps, stamped at the exposure. Gains from the tracking index Lambda =
                    sigma_a T^2 / sigma_m (Kalata: alpha = -(L^2 + 8 L - (L + 4) sqrt(L^2 + 8 L)) / 8, beta = (L^2 +
                    4 L - L sqrt(L^2 + 8 L)) / 4, the steady Kalman gains of the white-acceleration model), fps 60, 90
                    or 120, Lambda 0.4-3: with the vision's 0.3 mm noise at 60-120 fps a manoeuvre acceleration
                    sigma_a = Lambda sigma_m / T^2 of 0.4-13 m/s^2, against the sheet's sideways wobble on the plate of
                    6-19 m/s^2 (2-3 mm at 8-14 Hz): from a tuner who set the process noise for a smooth pose far below
                    the wobble to one who set it near it (one index for x, y and yaw). No lag at a constant rate (the
                    spin omega_B is seen right); the pose's wobble at the motion's frequency x 0.55-1.15 and -0.4..-37
                    deg (the bag's noise is added after the filter, as after every form's)
  fibrous_sheet     (outside) bending k_b, c_b x (1 + a) between neighbours along the sheet's x, x (1 - a) along its y
                    (a random sign: the fibres along either grid axis), a 0.35-0.6, i.e. a stiffness ratio 2.1-4 along
                    and across the fibres (a pasta filata cheese stretched into fibres, a cured meat cut along its
                    grain): the sheet's stiffness turns with it (no library effect is anisotropic in the sheet's frame)
fresh7 (written after fresh6 by an author who had read only the reality, the physics and the configs, none of the
diagnosis' code or results, before any diagnosis ran on them; a drive's filters and observer, a viscoelastic peel, a
friction with pre-sliding and no stiction, a smoothing filter in the camera's pipeline, and two effects outside the
library: a calibration error of the frame the camera measures in and a sheet that is not flat)
  notch_cascade_servo  a cascade with the trajectory's velocity and acceleration fed forward, a notch filter on the
                    torque reference (inside the velocity loop) tuned to a structural mode: torque / J = N(s) u, u = x''
                    + w_v (x' - q') + (w_v / tau) (x - q), N = (s^2 + 2 zeta_z w_n s + w_n^2) / (s^2 + 2 zeta_n w_n s +
                    w_n^2), zeta_z = zeta_n 10^(-depth / 20), on a rigid joint: H = N P / (s^2 + N (P - s^2)), P = s^2 +
                    w_v s + w_v / tau (without the notch, H = 1). f_n 20-60 Hz (the arm's first bending modes on joints
                    1-3; the bar's torsion, 18-35 Hz in torsion_kv, and the bracket on joint 4), depth 10-25 dB and
                    zeta_n 0.15-0.4 (a -3 dB width of about 0.3-0.8 f_n: drives' notch settings), f_v = f_n / (1.5-3)
                    (the velocity loop's crossover kept below the notched mode, as tuning guides require: a notch
                    inside the velocity bandwidth destabilises the cascade), tau = (3-6) / w_v (the position loop 3-6
                    x slower than the velocity loop); every draw is stable. The feed-forward torque goes through the
                    notch, which the feedback, slow against 8-14 Hz, corrects only in part: at the motion's 8-14 Hz
                    |H| 0.97-1.54 (joints 1-3) and 1.00-1.50 (joint 4), -55..+2 deg -- a gain that rises while the
                    phase lags, toward the notch (a lag's gain falls as its phase does); |H - 1| up to 6 % (10th
                    percentile), 14 % (median), 42 % (90th) over the band
  dob_servo         a position loop with a disturbance observer (acceleration-based control): a_ref = x'' + k_d (x' -
                    q') + k_p (x - q), the torque command / J_n u = a_ref + d^, the observer d^ = Q (u - q'') with the
                    drive's nominal inertia J_n, Q = w_q^2 / (s + w_q)^2 (from the encoder: Q s^2 q is proper), the
                    joint q'' = rho u - a_f tanh(q' / 0.02 rad/s), rho = J_n / J. With J_n = J the joint is the nominal
                    double integrator and follows the command exactly; otherwise H = (s^2 + k_d s + k_p) / (s^2 M + k_d
                    s + k_p), M = (1 - Q) / rho + Q (the true inertia shows above Q's bandwidth). k_p = w_c^2, k_d = 2
                    zeta w_c, f_c 10-25 Hz, zeta 0.7-1.0, f_q = (2-4) f_c (20-100 Hz: an observer on a position encoder
                    differentiated twice is noise-limited; kept above the loop it serves), rho 0.5-0.8 or 1.25-2 (the
                    inertia identified without the bar and plate, with another payload, or the motor's inertia alone
                    through a mis-entered ratio: off by 25-100 %; log-uniform), the joint's Coulomb friction a_f 2-10
                    rad/s^2 (joints 1-3) and 20-100 rad/s^2 (joint 4), 1-5 % of the rated acceleration (a third of the
                    peak, config/arm.yaml), which the observer removes at low frequency (no error at a constant
                    speed) and leaves a residual of 0.2-17 % of joints 1-3's small amplitude, 0.2-11 % of joint 4's, at
                    each reversal; every draw is stable (relative damping >= 0.29). At 8-14 Hz |H| 0.80-1.60, -42..+18
                    deg; |H - 1| up to 4 % (10th percentile), 10 % (median), 31 % (90th)
  rate_dependent_adhesion  a viscoelastic peel: the pull-off strength rises with the rate the contact opens (the
                    adhesive's dissipation at the peel front, Gent and Schultz's G = G0 (1 + (u / v0)^n)): F0 (1 + (u /
                    v0)^n) per tile (a quarter at each point) while the gap is below h_c, u the point's separating speed
                    (0 while it closes), none beyond h_c. F0 0.3-3 x m g (as the other adhesion forms), n 0.3-0.7
                    (viscoelastic peel exponents, 0.6 for rubbers), v0 10-50 mm/s (the tiles lift off at 1-70 mm/s in
                    these runs: the pull at lift-off 1.05-5 x F0), h_c 0.05-0.3 mm. A load above F0 peels at the speed
                    u* = v0 (load / F0 - 1)^(1 / n) instead of letting go. omega_B (A_p 10 deg, ratios 1.6 / 2.2 / 2.8,
                    nominal 69 / 151 / 384 deg/s): F0 0.3 x m g, v0 50 mm/s, n 0.7: 39 / 142 / 278; F0 1 x m g, v0 20
                    mm/s, n 0.5: 1 / 74 / 168 (a rate-independent pull of the same F0: 2 / 110 / 333); F0 3 x m g: the
                    sheet stops (0 / 0 / 27)
  dahl_friction     Dahl's friction (a bristle with pre-sliding and no stiction) in place of the regularised Coulomb
                    law at each contact point: a deflection z from 0 at each touch-down, z' = u - |u| (sigma0 / F_c) z
                    (u the point's slip velocity, solved exactly over each step), F_c = mu_k f (the object's mu_k: Dahl
                    has no mu_s), the force -(sigma0 z + sigma1 z'), sigma1 damping the bristle-and-tile mode as the
                    regularised law's spring (0.7 of critical); on a monotonic path F = F_c (1 - exp(-x / x_c)). x_c =
                    F_c / sigma0 at a tile's resting load 2-20 um (the contact's tangential compliance: the slice's
                    shear under a tile, G A / d, for a soft cheese's shear modulus of 1e3-1e4 Pa; the bristle mode 70-
                    220 Hz; the regularised law's stick spring gives 1.2 um at mu_s). The sheet slides from mu_k g on,
                    at any slip speed at the Coulomb level mu_k f, lags the plate by the pre-sliding x_c ln(1 / (1 - a /
                    (mu_k g))) below it and creeps under vibration (Dahl's drift). omega_B at ratios 1.6 / 2.2 / 2.8:
                    60-62 / 122-137 / 271-278 deg/s (nominal 69 / 151 / 384)
  ema_smoother      the pose (x, y, yaw) through an exponential moving average per frame in the vision pipeline, s_k =
                    alpha z_k + (1 - alpha) s_k-1, at 60, 90 or 120 fps, stamped at the exposure + a transport latency
                    L 0-15 ms: alpha 0.3-0.8 (a smoothing a user sets by eye against the 0.3 mm jitter of the pose).
                    A constant rate is seen (1 - alpha) / alpha frames + L late (2-54 ms), its slope (omega_B) right;
                    the wobble at 8-14 Hz through alpha / (1 - (1 - alpha) e^(-i w T)) e^(-i w L): x 0.26-0.97,
                    -6..-118 deg (the bag's noise is added after the filter)
  camera_scale_error  (outside, stage sensing) a calibration error of the frame the camera measures the object in:
                    the positions (about the plate's centre) scaled by 1 +- (3-8 %) and turned by 1-4 deg about the
                    camera's axis, the yaw offset by that angle (its rate unchanged): the ArUco board printed at 92-97 %
                    of its size (a printer's fit-to-page) or its size entered wrong, and glued onto the plate 1-4 deg
                    off the bar's axis. The object's wobble is seen 3-8 % too large or too small, 2-7 % of the x
                    wobble appears in y, omega_B is unchanged; applied in the case's run after the camera's sensing
                    form, so that the outside kind may draw it (no library effect scales or turns the positions)
  warped_sheet      (outside) a sheet with a permanent curl: every bending joint's rest angle phi0 (the spring -k_b (phi
                    - phi0)), |phi0| 0.15-0.3 rad, a dome (phi0 > 0: rim down, centre up) or a bowl (phi0 < 0: rim up),
                    either sign: a free curvature radius of 33-67 mm (a slice whose face dried and shrank, or cut from
                    a rolled or stacked block, curls like this; the sheet is floppy, k_b against its weight, so on the
                    plate its weight flattens most of it). Settled on the plate: 17-60 % of the contact points still
                    touch; a bowl rests toward its centre (the rim's 36 tiles carry 50-63 % of the load, flat 69 %) with
                    its rim 0.7-2.7 mm up, a dome on its rim (65-87 %). omega_B at ratios 1.6 / 2.2 / 2.8: dome 55-58 /
                    133-136 / 224-274, bowl 44-84 / 149-223 / 175-225 deg/s (nominal 69 / 151 / 384); ObjectConfig has
                    no field for a rest curvature
fresh8 (written after fresh7, blind to the diagnosis' code and results; each drawn to be visible at the low end of its
range: the reality with and without it, same seeds, A_p 10 deg, nominal omega_B 69 / 123 deg/s at ratios 1.6 / 2.0)
  delayed_digital_servo
                    a digital position loop at 250-1000 Hz whose output goes out one period late (compute, then write at
                    the next interrupt), the joint at a constant speed over each period: q_k+1 = q_k + K (x_k-1 -
                    q_k-1), K = T / tau, tau 3-8 periods (K 0.125-0.33, stable): H = K z^-2 / (1 - z^-1 + K z^-2); at
                    the weak end (1 kHz, tau 3 ms) x0.997 / 0.991, -8.9 / -15.1 deg at 8 / 14 Hz
  reference_smoothing_servo
                    the drive's position-reference moving average over T 4-16 ms (a jerk filter), then a first-order
                    loop tau 1-3 ms: H = (1 - e^(-s T)) / (s T) / (1 + s tau); weak end (T 4 ms, tau 1 ms) x0.995 /
                    0.983, -8.9 / -15.0 deg at 8 / 14 Hz (the window alone -5.9 / -10.0 deg)
  patchy_adhesion   a sticky film (butter, fat) on part of the plate only: a constant pull F0 per tile up to a gap h_b,
                    at contact points inside a disc of radius 25-40 mm (20-50 % of the 100 mm plate) centred within 25
                    mm of the plate's centre, none outside; F0 0.5-2 x weight, h_b 0.05-0.3 mm; weak end (F0 0.5 x
                    weight, radius 25 mm, 25 mm off centre) at ratios 1.6 / 2.0: omega_B 69 / 123 -> 59 / 117 deg/s,
                    cycle amplitude 2.42 / 2.89 -> 2.03 / 3.55 mm
  slip_weakening_friction
                    slip weakening: mu_s, mu_k x (1 - w (1 - exp(-D / D_c))), D a contact point's slip path (grows by
                    the slip while sliding, heals as exp(-t / tau_h) while stuck, 0 at lift-off): a fat film smeared out
                    by sliding; w 0.4-0.6, D_c 0.1-0.5 mm, tau_h 0.2-1 s; weak end (w 0.4, D_c 0.5 mm, tau_h 0.2 s) at
                    ratios 1.6 / 2.0: omega_B 69 / 123 -> 56 / 119 deg/s, amplitude 2.42 / 2.89 -> 2.81 / 2.54 mm
  hardening_mount   the torsional mode of bar + plate through a rubber-lined (hardening) clamp: phi'' + 2 zeta w_0 phi'
                    + w_0^2 (phi + phi^3 / phi_h^2) = -Theta_joint'', Theta_plate = Theta_joint + phi; f_0 18-30 Hz
                    (small-angle), zeta 0.05-0.2 (elastomer), phi_h 0.03-0.08 rad (the secant stiffness doubles at
                    phi_h); weak end (30 Hz, zeta 0.2, phi_h 0.03) at ratios 1.6 / 2.0: omega_B 69 / 123 -> 79 / 135
                    deg/s
  butterworth_pose  the pose (x, y, yaw) through a second-order digital Butterworth low-pass (bilinear, pre-warped) at
                    f_c 8-16 Hz, 60/90/120 fps, stamped at the exposure + 0-10 ms; weak end (60 fps, f_c 16 Hz, no
                    latency) at ratios 1.6 / 2.0: the cycle's phase -33 / -45 deg, its amplitude -2 / -3 %, omega_B
                    unchanged
  torn_sheet        a torn (or bitten) slice: the 6-10 tiles nearest a rim point (drawn angle) missing, 12-19 % of the
                    sheet, the rest as heavy as before (an off-centre mass and a ragged edge; ObjectConfig has no field
                    for it); weak end (6 tiles) at ratios 1.6 / 2.0: omega_B 69 / 123 -> 51 / 110 deg/s, amplitude 2.42
                    / 2.89 -> 2.30 / 3.35 mm
fresh9 (written after fresh8, blind to the diagnosis' code and results; each visible at the low end of its range: the
reality with and without it, same seeds, A_p 10 deg, nominal omega_B 69 / 126 deg/s, cycle amplitude 2.37 / 2.87 mm at
ratios 1.6 / 2.0)
  velocity_filter_servo
                    a cascade whose velocity feedback is an estimate low-passed by 1 / (1 + s T_f) (a differentiated
                    encoder's filter): q'' = w_v ((x - q) / tau - v_f), H = (w_v / tau) (1 + s T_f) / (T_f s^3 + s^2 +
                    w_v (1 + T_f / tau) s + w_v / tau); f_v 60-150 Hz, tau = (3-6) / w_v, T_f = (0.5-2) / w_v (the
                    filter's corner at 0.5-2 x the velocity bandwidth: the slower the filter, the less damped the loop,
                    relative damping >= 0.16 over the range); weak end (150 Hz, 3, 0.5) x0.992 / 0.975, -9.1 / -15.8 deg
                    at 8 / 14 Hz
  pi_velocity_servo
                    an industrial P-PI cascade with a band-limited current loop: v_ref = K_p (x - q), the current K_v (1
                    + 1 / (s T_n)) (v_ref - q') through 1 / (1 + s T_c), q'' = the current: H = K_v K_p (1 + s T_n) /
                    (T_n T_c s^4 + T_n s^3 + K_v T_n s^2 + K_v (1 + K_p T_n) s + K_v K_p); K_v = w_v, f_v 60-150 Hz
                    (joints 1-3), 100-200 Hz (joint 4), K_p = w_v / (3-6), T_n = (2-6) / w_v (around the symmetric
                    optimum's 4), current loop 800-1500 Hz (relative damping >= 0.39); weak end (150 / 200 Hz, 3, 6, 1.5
                    kHz) x0.989 / 0.971, -9.0 / -15.1 deg (joints 1-3) and x0.993 / 0.982, -6.8 / -11.6 deg (joint 4) at
                    8 / 14 Hz
  pressure_adhesion
                    a pressure-sensitive tack (a fatty film that wets the plate as far as it is pressed): at each
                    contact point a pull F0 min(N_max / N_sat, 1), N_max the peak contact force since the point touched
                    down, held while the gap stays below h_b, forgotten from h_b on; F0 0.5-2 x weight, N_sat 1.5-4 x
                    weight (a tile's resting load presses it to 25-67 %; the sheet's landings press it further), h_b
                    0.05-0.3 mm; weak end (F0 0.5 x weight, N_sat 4 x weight, h_b 0.05 mm) at ratios 1.6 / 2.0: omega_B
                    69 / 126 -> 26 / 114 deg/s, cycle amplitude 2.37 / 2.87 -> 0.90 / 2.60 mm
  grain_friction    friction anisotropic in the SHEET's frame (a fibrous slice's grain, turning with each tile): mu_s,
                    mu_k x (1 - a cos 2 psi), psi the friction force's (sliding: the slip's) angle to the tile's own x
                    axis, a +-(0.2-0.4) (the grain along either grid axis); weak end (a +0.2 / -0.2) at ratios 1.6 /
                    2.0: omega_B 69 / 126 -> 66 / 133 and 69 / 116 deg/s, cycle amplitude 2.37 / 2.87 -> 2.50 / 2.86 and
                    2.27 / 2.90 mm
  bar_sway          the bar's lateral (horizontal) bending mode, loaded by the plate and hub h above the bar's axis as
                    it turns: v'' + 2 zeta w_s v' + w_s^2 v = -h Theta_joint'', the plate moves sideways (Y) by v; f_s
                    15-20 Hz (a 0.5 m bar with its bracket, laterally softer than in the vertical), zeta 0.02-0.05, h
                    30-45 mm; weak end (20 Hz, zeta 0.05, h 30 mm) at ratios 1.6 / 2.0: omega_B 69 / 126 -> 65 / 113
                    deg/s, cycle amplitude 2.37 / 2.87 -> 2.10 / 2.66 mm
  resampled_pose    a camera at 30, 50 or 60 fps whose pose a fixed-rate node republishes at 100-200 Hz, each tick the
                    latest frame ready (processing 0-10 ms), stamped at the tick (header.stamp = now()): a hold of one
                    frame, a mean delay L + 1 / (2 fps), repeated poses; weak end (60 fps, 200 Hz, L 0) at ratios 1.6 /
                    2.0: the cycle's phase -23 / -31 deg, its amplitude -3 / -10 %, omega_B unchanged
  viscous_sheet     (outside) a warm, partly melted slice: the joint units' bending damping c_b x 30-60 (its retardation
                    time c_b / k_b 47-93 ms against the nominal 1.6 ms; ObjectConfig's c_b); weak end (x30) at ratios
                    1.6 / 2.0: omega_B 69 / 126 -> 64 / 134 deg/s
  plate_vibration   (outside) an external vertical vibration of the plate (a pump or a vibratory feeder on the same
                    frame): Z = a sin(2 pi f t + phase), f 25, 30 or 50 Hz, a (2 pi f)^2 8-15 m/s^2, invisible to the
                    encoders and not driven by the motion; weak end (50 Hz, 8 m/s^2) at ratios 1.6 / 2.0: omega_B 69 /
                    126 -> 72 / 127 deg/s, cycle amplitude 2.37 / 2.87 -> 2.45 / 2.89 mm
fresh10 (written after fresh9, blind to the diagnosis' code and results; each visible at the low end of its range: the
reality with and without it, same seeds, A_p 10 deg, 1.5 s runs fitted from 0.5 s on, nominal omega_B 69 / 122 deg/s,
cycle amplitude (the pose's x and y at the motion's frequency, root-sum-square) 2.37 / 2.87 mm at ratios 1.6 / 2.0)
  zv_shaper_servo   the drive's input shaper (vibration suppression, Singer and Seering's zero-vibration shaper) on the
                    position reference, then a first-order loop: two impulses, A1 = 1 / (1 + K) at once and A2 = K /
                    (1 + K) half a damped period T_d = 1 / (2 f_s sqrt(1 - zeta_s^2)) later, K = exp(-zeta_s pi / sqrt(1 -
                    zeta_s^2)): H = (A1 + A2 e^(-s T_d)) / (1 + s tau), a notch at f_s and a mean delay A2 T_d; f_s 25-50
                    Hz (the mode it is set to: the arm's first bending modes on joints 1-3, the bar's torsion and its
                    bracket on joint 4, above the motion's 8-14 Hz), zeta_s 0.02-0.1 (metal structures), tau 1-3 ms; at
                    8-14 Hz |H| 0.62-0.97, -63..-15 deg; weak end (50 Hz, 0.1, 1 ms) x0.968 / 0.903, -15.0 / -26.1 deg
                    at 8 / 14 Hz (the shaper alone x0.969 / 0.906, -12.2 / -21.1 deg)
  delayed_feedback_servo
                    a host loop on a velocity interface (ros2_control's trajectory controller on velocity command
                    interfaces): the drive is sent x' + k_p (x - q_read), q_read the joint state read d late (the read,
                    update, write cycle at 250-1000 Hz and a servo bus's round trip), its velocity loop first order, v'
                    = w_v (u - v): H = w_v (s + k_p) / (s (s + w_v) + w_v k_p e^(-s d)) (a delay inside the loop: the
                    late correction overshoots); k_p 30-60 1/s (the controller's position gain), d 2-5 ms, f_v 60-150
                    Hz (joints 1-3 and joint 4 drawn apart, d shared); every draw stable (k_p d <= 0.3), at 8-14 Hz |H|
                    1.07-1.50, -14..+7 deg, the resonant peak <= 1.55; weak end (30 1/s, 2 ms, 150 Hz) x1.074 / 1.088,
                    -0.9 / -4.4 deg at 8 / 14 Hz (without the delay x1.023 / 1.026, -2.3 / -4.9 deg)
  cohesive_adhesion strands of a sticky or melted food stretched between a lifted tile and the plate (a cohesive zone:
                    fracture mechanics' bilinear traction-separation law): at each contact point no pull while touching,
                    the pull rising as F0 h / h_p to its peak at h_p, then falling to 0 at h_c as the strands neck and
                    break; the damage stays: stretched once to h_max > h_p, the point pulls F0 (h_c - h_max) / (h_c -
                    h_p) h / h_max (back along the secant); broken from h_c on until the point touches again (a fresh
                    bond). Zero at contact and rising with the gap, unlike every other adhesion form. F0 0.5-2 x weight
                    per tile, h_p 0.05-0.15 mm, h_c 0.3-1 mm (the work of separation F0 h_c / 2, 0.2-2.6 uJ per tile);
                    weak end (F0 0.5 x weight, h_p 0.15 mm, h_c 0.3 mm) at ratios 1.6 / 2.0: omega_B 69 / 122 -> 61 /
                    117 deg/s, cycle amplitude 2.37 / 2.87 -> 2.26 / 2.83 mm
  wet_film_friction a thin liquid film between sheet and plate (water condensed on a cold plate, the serum a cheese
                    sweats): the asperities' Coulomb friction plus the film's viscous shear -c v_t at every contact point
                    in contact (a quarter of c at each), c = eta A / h_f per tile, independent of the load (log_strength-
                    ening multiplies mu_k); eta 1e-3 Pa s (water), A the tile's 1e-4 m^2, h_f 10-50 um: c 2-10 mN s/m per
                    tile (0.1-3 mN at the slip speeds of 0.05-0.3 m/s, against mu_k m g = 1 mN); weak end (2 mN s/m) at
                    ratios 1.6 / 2.0: omega_B 69 / 122 -> 68 / 125 deg/s, cycle amplitude 2.37 / 2.87 -> 2.22 / 2.86 mm
  arm_axial_mode    the distal arm (wrist, bar and plate) on the compliance of joints 1-2's gears along X, behind motor-
                    side encoders: the base-excited mode u'' + 2 zeta w_a u' + w_a^2 u = -X_joint'', X_plate = X_joint
                    + u (no other form moves the plate along X); f_a 15-30 Hz (small harmonic drives of 1-5e3 N m/rad on
                    0.3 m links, 1e4-5e4 N/m along X against the 1.5-3 kg they move), zeta 0.02-0.1; weak end (30 Hz,
                    0.1) at ratios 1.6 / 2.0: omega_B 69 / 122 -> 73 / 133 deg/s, cycle amplitude 2.37 / 2.87 -> 2.65 /
                    3.25 mm
  median_pose       a running median of the last n frames on the pose (x, y, yaw) in the vision pipeline (rejecting
                    the marker fit's outliers), n 3, 5 or 7, at 60, 90 or 120 fps, stamped at the exposure + L 0-10 ms:
                    an order filter, not a linear one: a ramp seen (n - 1) / 2 frames late, a single bad frame removed,
                    the wobble's peaks flattened; weak end (3 frames, 120 fps, L 0) at ratios 1.6 / 2.0: the cycle's
                    phase -24 / -30 deg, its amplitude -1 / -1 %, omega_B unchanged (69 / 122)
  raised_plate      (outside) the plate's top surface h above the bar's axis (the bar bolted under the plate instead of
                    through a hub: the bar's radius 7.5-12.5 mm + the 5 mm plate; the nominal surface contains the
                    axis): the surface's centre at h (-sin Theta, cos Theta - 1) off the nominal, a sideways swing in
                    phase with Theta at every frequency and a centripetal dip; h 8-18 mm; weak end (8 mm) at ratios 1.6
                    / 2.0: omega_B 69 / 122 -> 69 / 123 deg/s, cycle amplitude 2.37 / 2.87 -> 3.17 / 3.55 mm (its y part
                    0.63 / 0.97 -> 1.82 / 2.21 mm)
  spongy_contact    (outside) a soft underside: the contact law's k and c (eq. 1; ObjectConfig's k_contact,
                    c_contact) x 0.1-0.25 (a porous crumb or a creased skin under the slice, or a slice lying on a layer
                    of fat: its static overlap 1.9-2.9 x the nominal 22 um); weak end (x0.25) at ratios 1.6 / 2.0:
                    omega_B 69 / 122 -> 67 / 128 deg/s, cycle amplitude 2.37 / 2.87 -> 2.36 / 2.80 mm
fresh11 (written after fresh10, blind to the diagnosis' code and results; the same protocol as fresh10's: the reality
with and without the form, same seeds, A_p 10 deg, 1.5 s runs fitted from 0.5 s on, nominal omega_B 69 / 122 deg/s,
cycle amplitude 2.37 / 2.87 mm (its y part 0.63 / 0.97 mm) at ratios 1.6 / 2.0; for the nonlinear servos the
fundamental's gain and phase for joint 4 at A_p 10 deg)
  current_limited_servo
                    a drive at its peak current: the cascade with the trajectory's velocity and acceleration fed
                    forward, q'' = x'' + 2 w_c (x' - q') + w_c^2 (x - q) (exact tracking while it can), the acceleration
                    (torque over inertia) clipped at +-a_max; it bites at the motion's turning points, where x'' peaks
                    (A_p w^2: joint 4 440 / 690 / 1350 rad/s^2 at 8 / 10 / 14 Hz, joint 2 38 / 59 / 117 rad/s^2); a_max
                    joint 4 250-550 rad/s^2 (a gimbal-type motor's 0.15-0.35 N m peak on the bar, hub and plate's 6e-4
                    kg m^2), joints 1-3 25-55 rad/s^2 (10-20 N m on the 0.4 kg m^2 of the distal arm), w_c / 2 pi 10-25
                    Hz; weak end (55 / 550 rad/s^2, 10 Hz): joint 4 x1.000 / 0.949 / 0.512, 0 / -11 / -38 deg at 8 / 10
                    / 14 Hz; at ratios 1.6 / 2.0: omega_B 69 / 122 -> 69 / 132 deg/s, cycle amplitude 2.37 / 2.87 ->
                    2.37 / 2.82 mm
  back_emf_servo    a drive at its supply voltage: the same cascade, the acceleration bounded by the DC motor's
                    torque-speed line, [-a_s (1 + q' / v0), a_s (1 - q' / v0)] (the back-EMF k_e q' eats the voltage: the
                    torque falls with the speed in the direction of motion and grows braking against it), so it bites
                    between the turning points, where the joint is both fast and accelerating; v0 (no-load speed)
                    joint 4 8-12 rad/s (0.7-1.1 x the 11 rad/s peak of A_p 10 deg at 10 Hz: a motor sized with little
                    speed margin), joints 1-3 0.8-1.2 rad/s, a_s (stall) joint 4 350-700, joints 1-3 35-70 rad/s^2,
                    w_c / 2 pi 10-25 Hz; weak end (12 / 1.2 rad/s, 700 / 70 rad/s^2, 10 Hz): joint 4 x1.000 / 0.870 /
                    0.537, 0 / -7 / -17 deg at 8 / 10 / 14 Hz; at ratios 1.6 / 2.0: omega_B 69 / 122 -> 69 / 117 deg/s,
                    cycle amplitude 2.37 / 2.87 -> 2.37 / 2.71 mm (its y part 0.97 -> 0.77 mm at 2.0)
  triboelectric_adhesion
                    a dry sheet (a slice on its polymer interleaf, a dried skin) rubbed on a coated plate charges by
                    contact electrification: a charge fraction b per contact point, b' = (1 - b) |u| / s_c while the
                    point slides (u its slip speed), leaking as exp(-t / tau) always (lifted too); the image-charge pull
                    F b^2 / (1 + h / len)^2 (touching too, adding to the load), none beyond 4 len. F = sigma^2 A / (2
                    eps0) per tile: sigma 9-27 uC/m^2 (up to air's breakdown) on the 1e-4 m^2 tile: 0.2-1.6 x its
                    weight; s_c 5-20 mm of rubbing; tau 2-10 s (surface leakage in room air); len 3-8 mm (a tile-sized
                    charged patch); weak end (0.2 x weight, 20 mm, 2 s, 3 mm) at ratios 1.6 / 2.0: omega_B 69 / 122 ->
                    61 / 119 deg/s, cycle amplitude 2.37 / 2.87 -> 2.13 / 2.82 mm
  ratchet_friction  a plate with an asymmetric (sawtooth, fish-scale, one-way brushed) texture: mu_s, mu_k x (1 + a
                    cos psi), psi the slip's (or while sticking the impending slip's) angle to the plate's +x (the bar's
                    tip): odd in the direction, unlike the cos 2 phi forms; a 0.15-0.35 (forward / backward friction
                    ratios 1.35-2.1 of ratchet textures and snake-skin-like scales); weak end (0.15) at ratios 1.6 /
                    2.0: omega_B 69 / 122 -> 70 / 119 deg/s, cycle amplitude 2.37 / 2.87 -> 2.43 / 3.00 mm (its y part
                    0.63 / 0.97 -> 0.70 / 1.47 mm)
  table_rocking     the arm's base rocking on its table or trolley about y, driven by the reaction of the distal arm's
                    X'': psi'' + 2 zeta w_t psi' + w_t^2 psi = -kappa X'', kappa = m_d h_d / I_t (the moving 1.5-3 kg at
                    0.3-0.5 m over the 1-3 kg m^2 of arm, base and table top about the axis); the plate, l out and h up
                    from the axis, moves by h psi along X and -l psi vertically and pitches by psi (a vertical motion in
                    phase with X: a vibratory conveyor's); f_t 12-20 Hz (a light table or a trolley under a 10 kg
                    arm), zeta 0.02-0.08, kappa 0.4-1.2 1/m, h 0.3-0.5 m, l 0.9-1 m (the wrist's 0.45 m and the bar's
                    0.5 m); weak end (20 Hz, 0.08, 0.4 1/m, 0.3 m, 0.9 m) at ratios 1.6 / 2.0: omega_B 69 / 122 -> 70 /
                    123 deg/s, cycle amplitude 2.37 / 2.87 -> 2.46 / 2.97 mm; stronger draws (near 12 Hz, kappa 1)
                    walk the sheet along the bar off the plate within the run
  extrapolated_pose the vision node's latency compensation: each frame's pose carried ahead by the pipeline's latency
                    L along the last two frames' slope, z_k + L (z_k - z_k-1) / T, stamped at exposure + L (a dead-
                    reckoning predictor, as motion-capture and VR trackers do): a ramp seen exactly, a sinusoid with
                    H = (1 + (L / T)(1 - e^(-i w T))) e^(-i w L) against the truth at the stamp, |H| > 1; 60, 90 or 120
                    fps, L 10-40 ms; weak end (120 fps, 10 ms; |H| 1.21 / 1.31, -5 / -9 deg at 8 / 10 Hz) at ratios 1.6
                    / 2.0: omega_B unchanged (69 / 122), cycle amplitude 2.37 / 2.87 -> 2.86 / 3.76 mm, its x phase
                    -5 / -9 deg
  off_centre_sheet  (outside) the sheet laid off the plate's centre by hand: 3-7 mm across the bar (sign drawn) and
                    up to +-3 mm along it (the sheet's 40 mm radius on the 100 mm plate leaves 10 mm); off the bar's
                    axis the plate's roll lifts and drops it by y Theta''; weak end (3 mm across, 0 along) at ratios 1.6
                    / 2.0: omega_B 69 / 122 -> 69 / 123 deg/s, cycle amplitude 2.37 / 2.87 -> 2.38 / 2.98 mm; 5 mm at
                    ratio 2.0 walks the sheet off the plate within the run
  theta_zero_offset (outside) joint 4's zero off the plate's level (an absolute encoder's offset after re-assembly,
                    a hub clamped by eye): the plate turned 1-3 deg (sign drawn) further about the bar than the joint
                    says, at rest and through the motion, so the sheet rests on a side slope and the swing is lopsided;
                    weak end (1 deg) at ratios 1.6 / 2.0: omega_B 69 / 122 -> 70 / 97 deg/s, cycle amplitude 2.37 /
                    2.87 -> 2.39 / 3.32 mm (its y part 0.97 -> 2.13 mm at 2.0)
fresh12 (written after fresh11, blind to the diagnosis' code and results; the same protocol: the reality with and
without the form, same seeds, A_p 10 deg, 1.5 s runs fitted from 0.5 s on, nominal omega_B 69 / 122 deg/s, cycle
amplitude 2.37 / 2.87 mm at ratios 1.6 / 2.0; for the servos the fundamental's gain and phase for joint 4 at A_p 10 deg;
the strong ends checked at ratio 2.0, A_p 12 deg, where the nominal sheet's centre wanders up to 16 mm off the plate's
(at 2.8 and 12 deg the nominal sheet itself leaves the plate))
  windup_servo      a drive at its torque limit with a PI velocity loop: v_ref = x' + k_p (x - q) (velocity fed
                    forward), u = k_v e + I, e = v_ref - q', q'' = sat(u) (+-a_max), the integrator with back-
                    calculation anti-windup I' = (k_v e + sat(u) - u) / T_n (it keeps integrating while the limit holds,
                    unwound no faster than its own time constant): below the limit H = k_v (T_n s + 1)(s + k_p) / (T_n
                    s^3 + k_v (T_n s + 1)(s + k_p)) (x1.003-1.02 at 8-14 Hz, a slight overshoot); at the limit the
                    wound-up integrator carries the joint past the turning points and the loop drops, beyond a threshold
                    amplitude, into a lagging periodic motion (a jump: x0.5-0.7, -135..-150 deg), unlike the clipped
                    fed-forward cascades of fresh11. a_max joint 4 300-700 rad/s^2 (0.18-0.42 N m on the bar, hub and
                    plate's 6e-4 kg m^2), joints 1-3 30-70 rad/s^2 (12-28 N m on the 0.4 kg m^2 of the distal arm),
                    against A_p w^2 of 440 / 690 / 1350 (joint 4) at 8 / 10 / 14 Hz; k_v = 2 pi f_v, f_v 40-80 Hz
                    (joints 1-3), 60-120 Hz (joint 4), k_p = k_v / (3-6), T_n = (3-6) / k_v; with the fresh11 ranges
                    (down to 250 rad/s^2) and no anti-windup the integrator ran away (x8 at 10 Hz), so the drive has
                    back-calculation and the range starts at 300; weak end (70 / 700 rad/s^2, 80 / 120 Hz, 3, 6): joint
                    4 x1.003 / 1.006 / 0.680, +0.2 / +0.4 / -151 deg at 8 / 10 / 14 Hz; at ratios 1.6 / 2.0: omega_B 69
                    / 122 -> 70 / 126 deg/s, cycle amplitude 2.37 / 2.87 -> 2.42 / 2.94 mm; strong end (30 / 300, 40 /
                    60 Hz, 6, 3): omega_B 135 -> 54 deg/s at 2.0, the sheet on the plate
  window_velocity_servo
                    a cascade whose velocity is counted over a fixed window (the M method of encoder speed
                    measurement): q'' = w_v ((x - q) / tau - v_est), v_est = (q(t) - q(t - T_w)) / T_w: H = (w_v / tau)
                    / (s^2 + w_v (1 - e^(-s T_w)) / T_w + w_v / tau) (a moving difference, a delay of T_w / 2 inside
                    the velocity loop, not a first-order filter); f_v 60-150 Hz, tau = (3-6) / w_v, T_w = (0.5-1.5) /
                    w_v (0.5-4 ms: a window long enough for a 12-16 bit encoder's counts at these speeds, the velocity
                    loop tuned down with it; every draw stable, checked with a Pade approximant); weak end (150 Hz,
                    3, 0.5) x0.994 / 0.990 / 0.981, -9.1 / -11.4 / -15.9 deg at 8 / 10 / 14 Hz; at ratios 1.6 / 2.0:
                    omega_B 69 / 122 -> 68 / 120 deg/s, cycle amplitude 2.37 / 2.87 -> 2.34 / 2.84 mm (strong end 60
                    Hz, 6, 1.5: x0.80 / 0.73 / 0.61, -39 / -46 / -56 deg)
  stefan_adhesion   a thin liquid layer (brine or fat beads a slice sweats onto the plate) whose bridges resist their
                    own thickening, Stefan's viscous adhesion: at a contact point that has touched, -c (h_f / (h_f +
                    h))^3 u while it separates (u > 0), nothing while it approaches or rests, the bridge broken from a
                    gap h_c until the point touches again. For droplets of radius r_d covering a fraction phi of a tile
                    of area A, c = 1.5 eta phi A r_d^2 / h_f^3: eta 1-2 mPa s, phi 0.1-0.3, r_d 0.5-1 mm, h_f 20-50 um
                    give 0.03-10 N s/m; c 0.2-1 N s/m per tile (a pull of 2-10 mN at 10 mm/s against the tile's 2.6 mN
                    weight), h_f 20-50 um, h_c 0.2-0.5 mm (the beads' height); weak end (0.2, 20 um, 0.2 mm) at ratios
                    1.6 / 2.0: omega_B 69 / 122 -> 62 / 118 deg/s, cycle amplitude 2.37 / 2.87 -> 2.28 / 2.80 mm;
                    c 0.01-0.04 N s/m (a film of scattered small droplets) changed omega_B by < 1 % and was dropped
  rate_state_friction
                    Dieterich-Ruina rate-and-state friction at each contact point: mu = mu_k + a ln(1 + v / v0) + b
                    ln(1 + theta / theta0), theta the contact's age (0 at touch-down, theta' = 1 - v theta / D_c: it
                    grows with the time at rest and falls to D_c / v over a slip of a few D_c), theta0 = D_c / v0, v0 1
                    mm/s; the stick cap min(mu_s, mu at v = 0), b set so that a contact aged 1 s holds the nominal mu_s
                    (a breakaway test after a second's rest): fresh contacts slip at mu_k, the static friction heals
                    logarithmically between slips, the kinetic friction strengthens with the speed. a 0.01-0.03 (the
                    direct effect of polymers and gels, 0.01-0.03 of mu per e-fold of speed x the 0.4 of mu_k), D_c
                    5-30 um (the memory length of a soft surface's micro-contacts: its roughness); weak end (0.01, 30
                    um) at ratios 1.6 / 2.0: omega_B 69 / 122 -> 70 / 123 deg/s, cycle amplitude 2.37 / 2.87 -> 2.20 /
                    2.84 mm (a 0.005, D_c 50 um: 2.28 / 2.86 mm); strong end (0.03, 5 um): omega_B 135 -> 128 deg/s at
                    2.0, on the plate
  wrist_pitch_modes the distal arm along X on joints 1-2's gears (u) and the wrist, bar and plate pitching about joint
                    3 on its gear (delta), coupled through the assembly's centre of mass d below joint 3's axis: M y'' +
                    C y' + K y = -M (X'', 0), M = [[1, -mu d], [-mu d, mu r^2]] per unit of the X-moving mass, K =
                    diag(w_u^2, mu r^2 w_p^2), C likewise; the plate, l out along the bar and level with the axis, moves
                    by u along X, by -l delta vertically and pitches by delta (the pitch driven through the axial
                    mode's inertia, not directly by X'' as table_rocking's and plate_rocking's); invisible to the
                    encoders. f_u 25-35 Hz, f_p 30-45 Hz (a small harmonic drive, 2-6e3 N m/rad, under the 0.05-0.1 kg
                    m^2 of wrist, bar and plate), zeta 0.03-0.1 each, mu 0.3-0.6 (the assembly's share of the moving
                    mass), d 5-15 mm, r 0.25-0.35 m (0.5 m / sqrt 3 for the bar), l 0.5-0.6 m; softer draws (f_u 15-20,
                    f_p 18-25 Hz, zeta 0.02, d 20-30 mm) walked the sheet off the plate (a vertical motion in phase
                    with X), so the range starts at 25 / 30 Hz; weak end (35 / 45 Hz, 0.1, 0.3, 5 mm, 0.35 m, 0.5 m) at
                    ratios 1.6 / 2.0: omega_B 69 / 122 -> 72 / 131 deg/s, cycle amplitude 2.37 / 2.87 -> 2.57 / 3.15
                    mm; strong end (25 / 30 Hz, 0.03, 0.6, 15 mm, 0.25 m, 0.6 m): omega_B 135 -> 162 deg/s at 2.0, the
                    sheet's centre at most 21 mm off the plate's (nominal 16)
  ghk_predictor     the vision node's constant-acceleration tracker predicting the pose to its publish time: a
                    fading-memory g-h-k filter (triple pole at theta: g = 1 - theta^3, h = 1.5 (1 - theta)^2 (1 +
                    theta), k = 0.5 (1 - theta)^3), each frame's estimate carried ahead by the latency L, x + v L + a
                    L^2 / 2, stamped at exposure + L: a parabola seen exactly at its stamp, a sinusoid led and
                    amplified (unlike extrapolated_pose, a smoothed quadratic prediction); 60, 90 or 120 fps, theta
                    0.3-0.7 (light to heavy smoothing of the 0.3 mm jitter), L 10-40 ms; weak end (120 fps, 0.3, 10 ms;
                    |H| 1.22 / 1.42, +4 / +2 deg at 8 / 10 Hz) at ratios 1.6 / 2.0: omega_B unchanged (69 / 122), cycle
                    amplitude 2.37 / 2.87 -> 2.90 / 4.09 mm; strong end (60 fps, 0.7, 40 ms) |H| 1.85 / 1.63, -132 /
                    -165 deg
  dished_plate      (outside) the plate's top surface not flat: z = (x^2 + y^2) / (2 R), dished (R > 0, the centre low)
                    or domed (R < 0), the contact along the surface's local normal, the sheet laid on it; |R| 1-1.5 m,
                    a sag of 0.8-1.25 mm over the 100 mm plate (a thin pressed or heat-warped sheet-metal blade); |R|
                    2.5-6 m (0.2-0.5 mm) changed omega_B by 0.6-2 % only and was dropped; weak end (1.5 m) at ratios 1.6
                    / 2.0: dished omega_B 69 / 122 -> 67 / 117, domed 71 / 126 deg/s, cycle amplitude unchanged (2.36-
                    2.38 / 2.87 mm); at 1 m and ratio 2.0, A_p 12 deg: omega_B 135 -> 122 (dished) / 146 (domed) deg/s,
                    the sheet's centre at most 21 mm off (a dome of 0.8 m pushed it to 27 mm)
  skinned_sheet     (outside) a slice with a dried skin on one face: its bending joints k_b x (1 + a) bent rim-down
                    (the skin in tension), x (1 - a) rim-up (the skin buckling in compression), a 0.3-0.6 (a stiffness
                    ratio 1.9-4 between the two ways), its sign drawn (the skin up or down); ObjectConfig has one k_b;
                    weak end (a +0.3 / -0.3) at ratios 1.6 / 2.0: omega_B 69 / 122 -> 70 / 118 and 69 / 127 deg/s,
                    cycle amplitude 2.37 / 2.87 -> 2.38 / 2.88 and 2.37 / 2.87 mm; +-0.6 at ratio 2.0, A_p 12 deg:
                    omega_B 135 -> 133 / 145 deg/s, on the plate
fresh13 (written after fresh12, blind to the diagnosis' code and results; the same protocol at ratio 2.0: the reality
with and without the form, same seeds, no +-3 % perturbation, 1.2 s runs fitted from 0.5 s on, A_p 10 deg: nominal
omega_B 126 deg/s, cycle amplitude 2.87 mm; the strong ends also at A_p 12 deg (nominal 138 deg/s, 3.00 mm, the sheet's
centre at most 5 mm off the plate's); for the servos joint 4's fundamental gain and phase. Commanded joint speeds (ik
of B_p 3 mm, A_p 8-12 deg at ratios 1.6-2.8): joint 4 7-18 rad/s, joints 1 / 2 / 3 up to 0.67 / 1.33 / 0.67 rad/s, so
the speed limits below bite on joint 4 from about 9-20 rad/s and on joint 2 from 0.8-1.3 rad/s, in part of the runs)
  profiled_setpoint_servo
                    a motion controller's online setpoint generator re-planned every step toward the streamed target
                    x: the setpoint's velocity steered to x' + sgn(e) sqrt(2 a_max |e|) (e = x - r, the braking curve of
                    a trapezoidal profile onto the moving target), clipped to +-v_max, changed by at most a_max per unit
                    time; then a stiff position loop q' = (r - q) / tau. v_max joint 4 9-20 rad/s (the controller's
                    configured joint limit, set near the motion's 7-18 rad/s: a 3000-6000 rpm motor through 25-35:1
                    is 9-25 rad/s), joints 1-3 0.8-2.0 rad/s (a 3000 rpm motor through 160-400:1 harmonic drives),
                    a_max 2000-5000 (joint 4) and 150-400 rad/s^2 (joints 1-3, against their 600 and 6000 of
                    config/arm.yaml, above the commanded 350-1600 and 20-120), tau 1.5-4 ms; weak end (20 / 2 rad/s,
                    5000 / 400, 1.5 ms): joint 4 x0.996, -5.4 deg, omega_B 126 -> 125 deg/s, amplitude 2.86 mm; strong
                    end (9 / 0.8, 2000 / 150, 4 ms): x0.933, -18.8 deg, omega_B 133 deg/s; at A_p 12: x0.833, -34 deg,
                    omega_B 138 -> 126, on the plate
  valve_flow_servo  a flow-limited actuator behind a servo valve (a hydraulic or pneumatic rotary vane): q' = v_max
                    tanh((x(t - d) - q) / (v_max tau)), the valve's flow saturating smoothly with its spool's opening
                    (linear gain 1 / tau), the command d late (the valve's spool and the line's transport); v_max = Q_max
                    / D, the valve's rated flow over the vane's displacement: 9-20 rad/s (joint 4), 0.8-2.0 rad/s
                    (joints 1-3), tau 2-5 ms, d 0.5-2 ms; weak end (20 / 2, 2 ms, 0.5 ms): x0.991, -9.6 deg, omega_B
                    126 -> 125, amplitude 2.85 mm; strong end (9 / 0.8, 5 ms, 2 ms): x0.874, -34 deg, omega_B 118 deg/s,
                    amplitude 2.57 mm; at A_p 12: x0.800, -41 deg, omega_B 125, on the plate
  clamped_cascade_servo
                    a drive's discrete cascade at its control rate 1 or 2 kHz: the velocity command x'_k + k_p (x_k -
                    q_k) (the target's last increment fed forward) clamped at +-v_max, the velocity from the encoder's
                    last increment, a PI velocity loop u = k_v e + I, I += k_v T e / T_n, the torque per inertia held
                    over the period on motor and load (q'' = u); v_max the motor's no-load speed through its gear, 9-20
                    rad/s (joint 4), 0.8-2.0 (joints 1-3), f_v 30-60 Hz, k_p = w_v / (3-6), T_n = (4-8) / w_v (every
                    draw's sampled loop stable, checked on its eigenvalues); unlike clamped continuous slews, the PI
                    overshoots and the clamp cuts the fed-forward speed; weak end (2 kHz, 20 / 2, 60 Hz, 3, 8): x1.061,
                    +0.7 deg, omega_B 126 -> 135, amplitude 3.10 mm; strong end (1 kHz, 9 / 0.8, 30 Hz, 6, 4): x1.103,
                    -11 deg, omega_B 150 deg/s; at A_p 12: x0.956, -15 deg, omega_B 152, on the plate
  yield_bridge_adhesion
                    a viscoplastic paste (melted cheese, a fat or sugar glaze) with a yield stress bridging the sheet
                    and the plate: a bridge is made only where a contact point is pressed beyond a make force N_make
                    (the paste wets the plate under pressure), it then pulls F_y min(u / 1 mm/s, 1) per tile against
                    separation only (u > 0; nothing while the point rests or closes: a rigid-plastic, Bingham-like
                    strand), and breaks at a gap h_b, not remade until pressed again (a hysteresis between make and
                    break); F_y 0.5-2 x the tile's weight (the yield stress of a soft paste, 10-50 Pa, over 0.5-1 cm^2
                    of bridges), N_make 1.5-3 x a point's resting load (made by the landings and the rotation's
                    presses, not by resting), h_b 0.1-0.4 mm; weak end (0.5, 3, 0.1 mm): omega_B 126 -> 110 deg/s,
                    amplitude 2.74 mm; strong end (2, 1.5, 0.4 mm): omega_B 71 (A_p 12: 78) deg/s, on the plate
  elliptic_friction an orthotropic plate surface (a blade brushed or ground at an angle to the bar): the friction
                    limit is an ellipse, mu (1 + a) along its axis and mu (1 - a) across it, the axis at +-(20-70) deg
                    to the bar, and a sliding point's force follows maximum dissipation (f_i ~ m_i^2 (-v_i), normal to
                    the ellipse): not opposite to the slip, a sideways component anisotropic_mu's cos 2 phi caps
                    lack; a 0.15-0.35 (a friction ratio 1.35-2.1 along and across brushed or lapped metal); weak end
                    (0.15, 20 deg): omega_B 126 -> 165 deg/s, amplitude 2.90 mm; strong end (0.35, 45 deg): omega_B
                    154 (A_p 12: 155), the sheet's centre at most 17 mm off (nominal 5)
  jenkins_mount     the torsional mode of bar and plate through a clamp whose joint micro-slips (a Jenkins element:
                    a share r of the stuck stiffness through a Coulomb slider): phi'' + 2 zeta w_0 phi' + (1 - r) w_0^2
                    phi + z = -Theta_joint'', z' = r w_0^2 phi' held at +-r w_0^2 phi_y while it slips,
                    Theta_plate = Theta_joint + phi: stiff (f_0) and lightly damped at small twist, softer (f_0 sqrt(1
                    - r)) and friction-damped beyond phi_y, the loop's energy 4 z_y (Phi - phi_y) a cycle
                    (amplitude-dependent, unlike hardening_mount's elastic hardening and torsion_kv's viscous
                    damping); f_0 30-45 Hz, r 0.3-0.55 (the slipping joint's share: the softened mode at 20-38 Hz,
                    above the motion's 8-14 Hz; with f_0 25 Hz and r 0.7 (14 Hz) the sheet left the plate), phi_y
                    4-15 mrad (the twist at which a bolted clamp's interface begins to slip, against the 10-30 mrad
                    the motion twists it), zeta 0.01-0.03 (the metal's own); weak end (45 Hz, 0.3, 15 mrad, 0.03):
                    omega_B 126 -> 130 deg/s, amplitude 2.90 mm; strong end (30 Hz, 0.55, 4 mrad, 0.01): omega_B 144
                    (A_p 12: 195) deg/s, the sheet's centre at most 23 mm off (nominal 5), on the plate
  held_pose_dropouts
                    the marker lost in bursts (occluded, or washed out by glare on the wet sheet) and the node
                    republishing the last good pose with each frame's own stamp: a two-state (Gilbert) chain, a loss
                    followed by another with probability 1 - 1 / burst; 60, 90 or 120 fps, the fraction lost 0.1-0.3,
                    the mean burst 1.5-4 frames, stamped at the exposure + 0-10 ms; stale poses with fresh stamps
                    (frame_drops' frames are missing, not repeated); weak end (120 fps, 0.1, 1.5, 0): omega_B 126 ->
                    128 deg/s, amplitude 2.87 -> 2.45 mm, the pose's error 1.1 mm rms; strong end (60 fps, 0.3, 4,
                    10 ms): amplitude 2.19 mm, error 1.9 mm rms
  slotted_plate     (outside) a slotted (perforated) peel blade, slots along the bar shedding flour and steam: no
                    support where (y - offset) mod pitch < width; width 3-5 mm, pitch 12-20 mm (open area 15-42 %; real
                    perforated peels), offset drawn; weak end (3 mm / 20 mm): omega_B 126 -> 123 deg/s (-2 %), amplitude
                    2.90 mm; strong end (5 / 12 mm): omega_B 127 (A_p 12: 132), the sheet's centre at most 12 mm off;
                    8 mm slots at 12 mm threw the sheet off the plate, 5 mm at 20 mm changed omega_B by 1 %
  oval_sheet        (outside) an oval slice (a sausage or a loaf cut at a slant): the layout cut to an ellipse of the
                    outer radius along its long axis, aspect 0.65-0.85 across (a slant of 32-50 deg), at a drawn angle;
                    fewer tiles (each as heavy), an anisotropic inertia; weak end (0.85): omega_B 126 -> 94 deg/s,
                    amplitude 2.78 mm; strong end (0.65): omega_B 52 (A_p 12: 84) deg/s, on the plate
fresh14 (written after fresh13, blind to the diagnosis' code and results; fresh13's protocol at ratio 2.0: the reality
with and without the form, same seeds, no +-3 % perturbation, 1.2 s runs fitted from 0.5 s on, A_p 10 deg: nominal
omega_B 125 deg/s, cycle amplitude 2.88 mm, the sheet's centre at most 6 mm off the plate's; the strong ends also at A_p
12 deg (nominal 138 deg/s, 3.00 mm, at most 9 mm off); for the servos joint 4's fundamental gain and phase against the
ideal arm's. At ratio 2.0, A_p 10 deg joint 4 is asked for 11 rad/s and 690 rad/s^2 at most, joint 2 for about 0.9
rad/s and 59 rad/s^2)
  mesh_friction_servo
                    a gear whose friction is a share c of the torque it carries (the Coulomb friction of loaded tooth
                    or flexspline contacts grows with the mesh load; zero at zero torque, unlike the joints' constant
                    Coulomb friction of friction_comp_servo and dob_servo): the cascade with the trajectory's velocity
                    and acceleration fed forward, u = x'' + 2 w_c (x' - q') + w_c^2 (x - q), the joint q'' = u - c |u|
                    tanh(q' / 0.02 rad/s): the drive's efficiency 1 - c while it drives the load, its braking x (1 +
                    c) while the load drives it; c 0.15-0.35 (harmonic drives and small planetary gearboxes at 65-85 %
                    efficiency at these speeds, cold or lightly loaded), w_c / 2 pi 10-20 Hz (current_limited_servo's
                    cascade); weak end (0.15, 20 Hz): joint 4 x0.985, -0.9 deg, omega_B 125 -> 124 deg/s, amplitude
                    2.82 mm; strong end (0.35, 10 Hz): x0.870, -3.1 deg, omega_B 110 deg/s, amplitude 2.44 mm; at A_p
                    12: x0.870, omega_B 138 -> 123, on the plate
  speed_scaled_servo
                    a trajectory controller with speed scaling (a collaborative arm's controller slowing the program
                    down instead of stopping at a joint speed limit, the host's scaled trajectory controller
                    following it): the trajectory's own time tau runs at the rate s, s following min(1, min_j v_lim_j
                    / |x_j'(tau)|) through a first-order filter (t_s), every joint's set-point x_j(tau), then a
                    first-order drive (1.5-3 ms): the motion's shape kept, stretched in time where it is fast (the
                    joints fall behind the commanded clock, ever more; no clipping, unlike slew_limited and the speed
                    limits of fresh13); v_lim joint 4 7-10 rad/s (the wrist's configured limit, 400-570 deg/s, set
                    near the motion's 7-18 rad/s), joints 1-3 1.5-3 rad/s (reduced-mode limits of 90-170 deg/s), t_s
                    4-16 ms (the scaling follows within one or two of the controller's 2-8 ms cycles); weak end (10 /
                    3 rad/s, 4 ms, 1.5 ms): joint 4 x0.975, -49 deg (the clock's lag over the fit), omega_B 125 -> 120
                    deg/s, amplitude 2.78 mm; strong end (7 / 1.5 rad/s, 16 ms, 3 ms): omega_B 74 deg/s, amplitude
                    0.12 mm (the motion at about two thirds of the commanded rate, nothing left at the commanded
                    frequency); at A_p 12: omega_B 60, on the plate
  slip_clutch_servo a friction torque limiter (a slip clutch protecting the gear) between the motor, on a first-order
                    loop (1.5-3 ms) closed on its own encoder, and the joint's output, read by the output's encoder:
                    the output's speed follows the motor's with its acceleration held at +-a_s (slipping beyond,
                    static = kinetic), the slip's offset never corrected (the loop sees the motor); at each turning
                    point where the motion asks for more than a_s the output runs on, an offset that stays (the joint
                    wanders, unlike current_limited_servo, whose loop closes on the joint); a_s joint 4 350-600 rad/s^2
                    (a limiter set at 0.21-0.36 N m on the bar, hub and plate's 6e-4 kg m^2: 1-1.5 x a small motor's
                    rated torque), joints 1-3 35-60 rad/s^2; weak end (600 / 60, 1.5 ms): joint 4 x0.979, -7.6 deg,
                    omega_B 125 -> 127 deg/s, amplitude 2.83 mm, the sheet's centre at most 11 mm off; strong end (350 /
                    35, 3 ms): x0.647, -45 deg, omega_B 73 deg/s, amplitude 1.84 mm; at A_p 12: omega_B 82, on the
                    plate
  wiped_film_adhesion
                    a sticky film (a fat or syrup layer on the plate) that sliding wipes thin under a contact and that
                    wets it again while it sticks: at each contact point a pull F0 (1 - w) per tile up to a gap h_b,
                    full at touch-down (w = 0), w' = (1 - w) |u| / s_w while the point slides (u its slip speed), w'
                    = -w / tau_r while it sticks, kept while lifted below h_b, fresh after h_b (the adhesion falls
                    with the slip, where triboelectric_adhesion's grows with it and adhesion_dwell's grows with the
                    dwell from nothing); F0 0.5-2 x the tile's weight (as the other films), s_w 1-5 mm (of the order
                    of the contact's size under a 10 mm tile), tau_r 20-100 ms (a fat film's spreading back under a
                    stuck contact), h_b 0.05-0.3 mm; weak end (0.5, 5 mm, 100 ms, 0.05 mm): omega_B 125 -> 129 deg/s,
                    amplitude 2.77 mm; strong end (2, 1 mm, 20 ms, 0.3 mm): omega_B 141 (A_p 12: 149) deg/s, amplitude
                    2.69 mm, on the plate
  area_lag_friction the real contact area of a soft slice creeping after it is loaded (a standard linear solid: an
                    elastic share of the area at once, a share b retarded by tau): the friction caps mu (1 - b) N + mu
                    b N_a, N_a (per contact point, 0 at touch-down) following N with tau while the load grows and at
                    once while it falls (the area shrinks elastically); a landing point slides more easily than a
                    resting one of the same load (a load history, unlike rate_state_friction's age and speed); b
                    0.2-0.4, tau 10-50 ms (the fast retardation of soft cheese and dough); with the whole area
                    retarded (b = 1, tau 5 ms) the sheet's centre walked 36 mm off the plate's; weak end (10 ms, 0.2):
                    omega_B 125.4 -> 124.5 deg/s, amplitude 2.96 mm; strong end (50 ms, 0.4): omega_B 121 (A_p 12:
                    140) deg/s, amplitude 3.04 mm, on the plate
  keyed_hub_play    the plate's hub keyed (or set-screwed) on the bar with a clearance: free within +-delta (the plate
                    turning on its own inertia), the key's torsional stiffness and damping beyond it, phi'' + [|phi|
                    > delta] (2 zeta w_0 phi' + w_0^2 (phi - delta sgn phi)) = -Theta_joint'', Theta_plate =
                    Theta_joint + phi (a play with impacts at the plate, invisible to the encoders: backlash_lag's
                    play is the joint's); f_0 30-50 Hz (the key engaged: the bar's torsion with its hub), zeta
                    0.02-0.05 (metal on metal), delta 1.5-5 mrad (a clearance of 0.015-0.05 mm at a 5 mm key: a loose
                    fit or a worn keyway); weak end (50 Hz, 0.05, 1.5 mrad): omega_B 125 -> 138 deg/s (without the
                    clearance 130), amplitude 2.93 mm; strong end (30 Hz, 0.02, 5 mrad): omega_B 133 (without the
                    clearance 136; A_p 12: 149) deg/s, amplitude 3.13 mm, the sheet's centre at most 16 mm off at A_p
                    12 (nominal 9), on the plate
  stale_transform_pose
                    a world-fixed camera whose node puts each exposure's view into the plate's frame with the newest
                    plate transform it has when done, d after the exposure (tf's latest instead of the exposure's
                    time): p_est = T(t + d)^-1 T(t) p, T the plate's X along the bar and roll Theta, so x gains X(t) -
                    X(t + d) and (y, z) turn by Theta(t) - Theta(t + d): the plate's own motion leaks into the pose,
                    stamped right at the exposure (frame_latency's poses are right and their stamps late); 60, 90 or
                    120 fps, d 5-25 ms (processing 8-30 ms, the joint states 2-5 ms old); weak end (120 fps, 5 ms):
                    omega_B unchanged (125 deg/s), amplitude 2.88 -> 3.15 mm; strong end (60 fps, 25 ms): 3.86 mm
  ring_sheet        (outside) a ring slice (a pineapple or bagel ring, a slice cut around a core): the tiles within
                    hole x the outer radius missing, hole 0.3-0.5 (4-12 of the 52 tiles, each as heavy), the sheet's
                    inertia per mass higher; weak end (0.3): omega_B 125 -> 121 deg/s, amplitude 2.90 mm; strong end
                    (0.5): omega_B 113 (A_p 12: 126) deg/s, amplitude 2.94 mm, on the plate
fresh15 (written after fresh14, blind to the diagnosis' code and results; fresh14's protocol at ratio 2.0 with another
run seed: the reality with and without the form, no +-3 % perturbation, 1.2 s runs fitted from 0.5 s on, A_p 10 deg:
nominal omega_B 125.5 deg/s, cycle amplitude 3.04 mm, the sheet's centre at most 7 mm off the plate's; the strong ends
also at A_p 12 deg (nominal 139 deg/s, 3.20 mm, at most 9 mm off); for the servos the fundamental gain and phase of
joints 2 and 4 against the ideal arm's (at A_p 10 deg joint 1 moves 7.6 mrad, joint 2 15 mrad, joint 4 175 mrad; joint
2 is asked for 60 rad/s^2 at most, joint 1 for 30). Two of the servos fault one joint only, as real arms do (joint 1
or 2: the joints that move the plate along the bar; joint 3 moves no X); the third fault all joints share)
  backlash_link_servo
                    every joint's motor on a first-order loop (tau 1.5-3 ms) closed on the motor; one link (joint 1 or
                    2, drawn) behind a gear with a play, coasting on its own inertia inside it and on the gear's mesh
                    stiffness beyond: phi'' + [|phi| > delta] (2 zeta w_g phi' + w_g^2 (phi - delta sgn phi)) = -q_m'',
                    q_link = q_m + phi (backlash_lag's play is massless and on every joint, keyed_hub_play's at the
                    plate, invisible to the encoders); delta 0.5-1.5 mrad (a lost motion of 1-3 mrad, 3.4-10 arcmin:
                    a worn planetary stage or a loose output coupling), f_g 30-50 Hz (a link of 0.1-0.5 kg m^2 on 1-5e4
                    N m/rad once engaged, two_mass_servo's range), zeta 0.05-0.15 (steel teeth with their grease);
                    weak end (joint 2, 1.5 ms, 0.5 mrad, 50 Hz, 0.15): joint 2 x1.083, -6.1 deg (joint 4 x0.996, -5.4
                    deg: the loop alone), omega_B 125.5 -> 129.6 deg/s, amplitude 3.03 mm; strong end (3 ms, 1.5 mrad,
                    30 Hz, 0.05): on joint 2 x1.225, -11.8 deg, omega_B 138 deg/s, amplitude 4.28 mm, the sheet's
                    centre at most 13 mm off (A_p 12: omega_B 163 deg/s, 13 mm), on joint 1 omega_B 122 deg/s
  dragging_brake_servo
                    a joint's holding brake that does not fully release (a worn brake's air gap, a low brake supply:
                    the disc drags), on joint 1 or 2 (drawn): the P-PI cascade of every joint with the velocity fed
                    forward, v_ref = x' + k_p (x - q), u = k_v e + I, I' = k_v e / T_n (e = v_ref - q'), q'' = u - f;
                    on the braked joint f a breakaway friction: stuck (q' = 0) while |u| <= a_s, sliding against a_c +
                    (a_s - a_c) exp(-(q' / v_s)^2) (a Stribeck fall to a_c), so that it sticks at the turning points
                    where the drive asks for less than a_s and the integrator breaks it away (friction_comp_servo's
                    Coulomb friction is on every joint, with a compensation, and has no breakaway); a_s 40-100 rad/s^2
                    (16-40 N m on the distal arm's 0.4 kg m^2: a dragging brake's share of a 100-200 N m holding
                    torque, against the 30-60 rad/s^2 the motion asks of joints 1-2 at their turning points), a_c
                    0.5-0.8 a_s, v_s 5-20 mrad/s (joint 2 moves at up to 0.95 rad/s), k_v = 2 pi f_v, f_v 60-120 Hz
                    (joints 1-3), 80-150 Hz (joint 4), k_p = k_v / (3-5), T_n = (4-6) / k_v (the drive's linear part
                    within x1.00-1.03 at 10 Hz); weak end (joint 2, 40 rad/s^2, 0.8, 20 mrad/s, 120 / 150 Hz, 3, 6):
                    joint 2 x1.011, +0.2 deg, omega_B 125.5 -> 124.6 deg/s, amplitude 3.05 mm; strong end (100 rad/s^2,
                    0.5, 5 mrad/s, 60 / 80 Hz, 5, 4): on joint 1 omega_B 134 deg/s (A_p 12: 146), amplitude 3.18 mm; on
                    joint 2 x1.084, -2.6 deg there (the cascade alone x1.06, +1.2 deg), omega_B 121 deg/s; on the
                    plate
  host_stall_servo  a host loop on the drives' velocity interface (ros2_control's velocity command interfaces, a
                    vendor's speedj streaming) on a non-real-time host that stalls now and then (a page fault, the
                    vision pipeline on the same cores: the controller manager's overruns): every host cycle at 500 or
                    1000 Hz sends x' + k_p (x - q) to all joints in one packet, a stalled cycle sends nothing and every
                    drive keeps its last velocity command; the drive's velocity loop first order, v' = w_v (u - v);
                    stalls start as a Poisson process of 1-4 per second and last 0.5-1.5 x 3-8 ms (the overruns of a
                    loaded desktop kernel), k_p 40-60 1/s (the controller's position gain), f_v 100-200 Hz; the joints
                    run on with their last speed through a stall, the position gain pulls them back over 1 / k_p
                    (every joint at once: the fault all joints share; delayed_feedback_servo's loop has a fixed delay
                    and no stall); weak end (1000 Hz, 60 1/s, 200 Hz, 1 per s, 3 ms): joint 4 x1.045, -2.6 deg (the
                    host loop without stalls x1.044, -2.4 deg), omega_B 125.5 -> 134 deg/s, amplitude 3.12 mm; strong
                    end (500 Hz, 40 1/s, 100 Hz, 4 per s, 8 ms): x1.107, -8.1 deg, omega_B 151 (A_p 12: 165) deg/s,
                    amplitude 3.47 mm, the sheet's centre at most 16 mm off at A_p 12; 8 stalls a second of 12 ms threw
                    the sheet off the plate
  wetting_adhesion  a dry slice laid on a wet plate (rinsed, or brine on it), its underside taking the water up where
                    it touches and drying where it is lifted: at each contact point a pull F0 w per tile up to a gap
                    h_b, w the underside's wetness, w' = (1 - w) / tau_w while touching, w' = -w / tau_d while lifted
                    (kept on the sheet, never broken, 0 at the run's start): the adhesion grows through the run where
                    the sheet rests and is weak where it slides off onto dry plate (adhesion_dwell's bond is the
                    contact's, broken at h_b and re-made, within 20-200 ms); F0 0.5-2 x the tile's weight (as the other
                    films), tau_w 0.2-1 s (a cheese or bread surface's uptake from a water film), tau_d 3-10 s (drying
                    in room air), h_b 0.05-0.3 mm; weak end (0.5, 1 s, 3 s, 0.05 mm): omega_B 125.5 -> 124.8 deg/s,
                    amplitude 3.02 mm; strong end (2, 0.2 s, 10 s, 0.3 mm): omega_B 112 (A_p 12: 130) deg/s, amplitude
                    2.70 mm, on the plate
  nap_friction      a slice whose underside has a nap (the slicer's blade drags the surface's fibres one way: like
                    velvet, rougher against the lay): mu_s, mu_k x (1 + a cos psi), psi the slip's (or while sticking
                    the impending slip's) angle to the sheet's rough direction, at a drawn angle b in the sheet's frame
                    (odd in the direction and turning with the sheet: ratchet_friction's texture is the plate's,
                    grain_friction's cos 2 psi even); a 0.04-0.1 (forward / backward friction ratios 1.08-1.22; a 0.15
                    walked the sheet 28 mm off the plate's centre, 0.35 off the plate), b 0-2 pi; weak end (0.04):
                    omega_B 125.5 -> 123.7 deg/s, amplitude 3.28 mm, the sheet's centre at most 12 mm off; strong end
                    (0.1): omega_B 120 (A_p 12: 136) deg/s, amplitude 3.63 mm, at most 19 mm off (A_p 12: 24)
  zener_bushing     the plate's hub on a rubber torsion bushing, a standard linear solid: a relaxed spring w_0^2 and a
                    Maxwell branch (spring w_1^2 in series with a dashpot, relaxing with tau) in parallel, phi'' + w_0^2
                    phi + w_1^2 (phi - z) = -Theta_joint'', z' = (phi - z) / tau, Theta_plate = Theta_joint + phi: the
                    bushing stiffer the faster it is twisted (f_0 relaxed, f_0 r unrelaxed) and damped most near 1 / (2
                    pi tau), no viscous term (torsion_kv's damping is viscous, hardening_mount's stiffness grows with
                    the twist, not its rate); f_0 22-30 Hz (a bushed hub: softer than keyed_hub_play's 30-50 Hz), r
                    1.3-1.7 (rubber mounts' dynamic-to-static stiffness ratio), tau 2-8 ms (the loss peak at 20-80 Hz,
                    about the mode); weak end (30 Hz, 1.3, 8 ms): omega_B 125.5 -> 135 deg/s, amplitude 3.05 mm;
                    strong end (22 Hz, 1.7, 2 ms): omega_B 144 (A_p 12: 179) deg/s, amplitude 3.32 mm, the sheet's
                    centre at most 11 mm off (A_p 12: 23); f_0 18 Hz, r 1.8 threw the sheet off the plate at A_p 12
  interpolated_tf_pose
                    a world-fixed camera whose node looks the plate's transform up at each exposure's stamp, which tf2
                    interpolates (linearly, slerp about the bar's fixed axis) between the transforms published from
                    the joint states at a low rate (a servo bus polled at 30-60 Hz, or a throttled joint-states
                    topic): p_est = T_i(t)^-1 T(t) p, x gains X(t) - X_i(t), (y, z) turn by Theta(t) - Theta_i(t), X_i,
                    Theta_i the interpolation between samples at f_tf (its phase drawn): the motion between the
                    samples leaks into the pose, at the sampling's beat with the motion (stale_transform_pose's
                    transform is a fixed lead ahead, this one right at the samples and cut short between them),
                    stamped at the exposure; 60, 90 or 120 fps, f_tf 30-60 Hz (2-8 samples a cycle of 8-14 Hz); weak
                    end (120 fps, 60 Hz): omega_B unchanged (125.5 deg/s), amplitude 3.04 -> 2.79 mm; strong end (60
                    fps, 30 Hz): 2.18 mm (A_p 12: 3.20 -> 2.31 mm)
  lopsided_sheet    (outside) a slice cut as a wedge (the slicer's carriage not square to the block, a loaf's face
                    slanting): its tiles' mass (and inertia) x (1 + g d / d_max), d the tile centre's distance from the
                    sheet's centre along a drawn direction, g 0.15-0.35 (the thick edge 1.35-2.1 x the thin one), the
                    sheet's mass kept, its geometry, contact and stiffness unchanged: the centre of mass 1.7-4 mm off
                    the centre the camera fits, uneven loads on the contact points (ObjectConfig has one tile mass);
                    weak end (0.15): omega_B 125.5 -> 123 deg/s (along the plate's y: 126), amplitude 3.23 mm, the
                    sheet's centre at most 13 mm off; strong end (0.35): omega_B 119 (A_p 12: 136) deg/s, amplitude
                    3.48 mm, at most 20 mm off (A_p 12: 25); 0.6 walked it 30 mm off
fresh16 (written after fresh15, blind to the diagnosis' code and results; fresh15's protocol with another run seed:
ratio 2.0, the reality with and without the form, same seeds, no +-3 % perturbation, 1.2 s runs fitted from 0.5 s on,
A_p 10 deg: nominal omega_B 125.6 deg/s, cycle amplitude 2.87 mm, the sheet's centre at most 3.8 mm off the plate's;
for the servos the fundamental gain and phase of joints 2 and 4 against the ideal arm's)
  cubic_interpolated_servo
                    a drive in interpolated position mode (CiA 402's cubic sub-mode, a vendor's streaming interface)
                    that re-samples the streamed set-points x_k at its own cycle: over each update period T the Hermite
                    cubic from x_k-1 to x_k, its end slopes the backward differences (x_k-1 - x_k-2) / T and (x_k -
                    x_k-1) / T (continuous in value and slope, unlike foh_lag's ramps, and a period late), then a
                    first-order loop tau; update rate 100-250 Hz (the host's streaming rate), phase drawn, tau 1-3 ms;
                    weak end (250 Hz, 1 ms): joints 2 and 4 x0.999, -18 deg, omega_B 125.6 -> 127.0 deg/s, amplitude
                    2.87 -> 2.88 mm; strong end (100 Hz, 3 ms): x0.989, -48 deg, omega_B 128.0 deg/s, amplitude 2.83 mm
  dead_time_servo   a voltage-mode drive (no current loop: small servos, PWM-mode smart actuators) whose inverter's dead
                    time (t_d 1.5-3 us at 20 kHz PWM: t_d f_pwm 3-6 % of the bus voltage) is lost towards zero at every
                    current reversal: the P-PI cascade with the velocity fed forward, v_ref = x' + k_p (x - q), u = k_v
                    e + I, I' = k_v e / T_n, the joint q'' = sgn(u) max(|u| - a_d, 0) (crossover distortion: no torque
                    while the command is within the dead band; a dead zone on the torque, where deadband_servo's is on
                    the position error and friction's on the speed's sign); a_d the same share of the joint's peak
                    acceleration (config/arm.yaml: 600 and 6000 rad/s^2): 18-36 rad/s^2 (joints 1-3), 180-360 rad/s^2
                    (joint 4), f_v 60-120 Hz (joints 1-3), 80-150 Hz (joint 4), k_p = k_v / (3-5), T_n = (4-6) / k_v
                    (dragging_brake_servo's cascade); weak end (3 %, 120 / 150 Hz, 3, 6): joint 2 x1.008, +0.6 deg,
                    joint 4 x1.003, +0.3 deg, omega_B 125.6 -> 126.9 deg/s, amplitude 2.90 mm; strong end (6 %, 60 /
                    80 Hz, 5, 4): joint 2 x1.127, +2.0 deg, joint 4 x1.046, +1.6 deg, omega_B 144.3 deg/s, amplitude
                    3.18 mm
  inertia_mismatch_servo
                    the cascade with the trajectory's acceleration fed forward through the drive's load inertia, set
                    at commissioning 20-40 % too low or too high (the same sign on every joint: the plate, bar or
                    payload left out of, or counted twice in, the inertia ratio), u = r x'' + 2 w_c (x' - q') + w_c^2 (x
                    - q), H = (r s^2 + 2 w_c s + w_c^2) / (s^2 + 2 w_c s + w_c^2) (exact with r = 1; feedforward_servo's
                    mis-set gain is the velocity's, in a cascade without acceleration feed-forward); r = 1 +- (0.2-
                    0.4), w_c / 2 pi 10-20 Hz (current_limited_servo's cascade); weak end (r 1.2 / 0.8, 20 Hz): x0.976,
                    +1.9 deg / x1.025, -1.8 deg on every joint, omega_B 125.6 -> 121.3 / 130.3 deg/s, amplitude 2.80 /
                    2.95 mm; strong end (1.4, 10 Hz): x1.021, +11.6 deg, omega_B 128.8 deg/s (0.6, 10 Hz: x1.021,
                    -11.6 deg, 129.1 deg/s)
  pendular_bridge_adhesion
                    a pendular capillary bridge of fixed volume (brine or melted fat held between a tile's asperities
                    and the plate): at each contact point a pull F0 (1 - h / sqrt(h^2 + s_v^2)) (the sphere-plane bridge
                    of volume V at constant volume, s_v = sqrt(V / (pi R)), Pitois et al. 2000; F0 = 2 pi R gamma cos
                    theta), formed when the point touches, ruptured from h_r = (1 + theta / 2) V^(1/3) (Lian et al.'s
                    rupture distance) until it touches again: a pull that falls steeply at first (slope -F0 / s_v) and
                    then with a long 1 / h^2 tail (adhesion_meniscus' falls linearly, adhesion_power's from a length
                    that is not the volume's, neither breaks at a volume's distance); F0 0.3-1 x the tile's weight
                    (gamma 0.03-0.07 N/m on 1-3 mm asperities, four to eight bridges per tile), s_v 20-50 um, R 1-3 mm
                    (V 1.3e-12-2.4e-11 m^3), theta 0-1 rad: h_r 0.11-0.43 mm; weak end (0.3, 20 um, 1 mm, 0): omega_B
                    125.6 -> 123.0 deg/s, amplitude 2.77 mm; strong end (1.0, 50 um, 3 mm, 1 rad): omega_B 78.5 deg/s,
                    amplitude 1.99 mm (F0 2 x weight with s_v 80 um stopped the sheet's spin)
  ploughing_friction
                    the plate's hard asperities (a knurled, sand-blasted or perforated-embossed blade) ploughing
                    furrows in the soft underside: Bowden and Tabor's ploughing term added to the adhesive friction,
                    mu_s, mu_k + a sqrt(delta / delta_0) at each contact point, delta its overlap, delta_0 a point's
                    static overlap under a tile's resting load (the ploughing coefficient of a spherical asperity grows
                    as the square root of its indentation): a friction that grows with the local load (N^(1 / (2 e)) x
                    N) and with a landing's press, where load_dependent_mu's falls with it; a 0.1-0.3 (the ploughing
                    share of a soft solid's friction on rough steel); weak end (0.1): omega_B 125.6 -> 125.0 deg/s,
                    amplitude 2.84 mm, the sheet's centre at most 4.6 mm off (nominal 3.8); strong end (0.3): omega_B
                    122.8 deg/s, amplitude 2.78 mm
  grommet_mount     the plate's hub on filled-elastomer grommets whose loss is rate-independent (structural
                    damping, a loss factor eta nearly constant over frequency: Reid's hysteretic spring), phi'' + w_0^2
                    (phi + eta |phi| sgn(phi')) = -Theta_joint'', Theta_plate = Theta_joint + phi: the spring stiffer
                    by eta while twisting away from rest and softer by eta returning, a free decay by sqrt((1 - eta) /
                    (1 + eta)) every half cycle at any amplitude and frequency (torsion_kv's damping is viscous,
                    zener_bushing's peaks at one rate, jenkins_mount's slips beyond a twist); f_0 25-40 Hz, eta 0.1-0.4
                    (filled natural rubber to butyl); weak end (40 Hz, 0.4): omega_B 125.6 -> 139.8 deg/s, amplitude
                    2.94 mm; strong end (25 Hz, 0.1): omega_B 146.2 deg/s, amplitude 3.00 mm, the sheet's centre at
                    most 6.6 mm off (22 Hz, 0.1: 10.6 mm)
  lens_distortion_pose
                    the camera's lens distortion not calibrated out (a wide-angle board camera close above the plate,
                    its intrinsics taken from the datasheet): the tiles seen radially displaced about the principal
                    point c, c + (p - c)(1 + k1 rho^2), rho = |p - c| / H the normalised image radius, the pose fitted
                    to those points; k1 -0.2..-0.4 (the barrel distortion of 90-120 deg lenses), H 0.10-0.15 m (the
                    camera's height over the plate), c 10-25 mm off the plate's centre at a drawn angle (the camera
                    beside the bar, looking down; the principal point off the sensor's centre); 60, 90 or 120 fps,
                    stamped at the exposure: the sheet shrinks towards c the farther it is (a non-linear map of the
                    positions, camera_scale_error's is linear); weak end (-0.2, 0.15 m, 10 mm): omega_B unchanged
                    (125.6 deg/s), amplitude 2.87 -> 2.82 mm; strong end (-0.4, 0.10 m, 25 mm): amplitude 2.51 mm
  floured_plate     (outside) a peel dusted with flour or semolina in a patch, the grains rolling between sheet and
                    plate: mu_s, mu_k x f at the contact points over a disc of radius 20-35 mm centred within 20 mm of
                    the plate's centre, the rest of the plate bare; f 0.4-0.7 (dusted dough slides at 30-60 % less
                    friction); ObjectConfig has one mu for the whole plate; weak end (0.7, 20 mm, 20 mm off): omega_B
                    125.6 -> 123.8 deg/s, amplitude 2.94 mm, the sheet's centre at most 12 mm off (nominal 3.8); strong
                    end (0.4, 35 mm, centred): omega_B 110.1 deg/s, amplitude 3.03 mm, at most 8.4 mm off
fresh17 (written after fresh16, blind to the diagnosis' code and results; fresh16's protocol with another run seed:
ratio 2.0, the reality with and without the form, same seeds, no +-3 % perturbation, 1.2 s runs fitted from 0.5 s on,
A_p 10 deg: nominal omega_B 125.8 deg/s, cycle amplitude 2.88 mm (its y part 0.97 mm), the sheet's centre at most 3.3 mm
off the plate's; the strong ends also at A_p 12 deg (nominal 138.9 deg/s, 3.03 mm, at most 4.4 mm off); for the servos
the fundamental gain and phase of joint 4 against the ideal arm's (joints 1-3 exact in both); for the sensing forms the
pose's error, rms against the exposure's truth)
  regen_bus_servo   joint 4's small drive without a braking resistor (a 24 V integrated servo: the braking energy goes
                    into its bus capacitor): every joint on the cascade with the trajectory's velocity and acceleration
                    fed forward, q'' = u, u = x'' + 2 w_c (x' - q') + w_c^2 (x - q) (exact while it can); per unit
                    inertia joint 4's drive draws p = u q' + u^2 / b from its bus (the mechanical power and the
                    winding's copper loss, b = k_t^2 / (R J), the inverse of its mechanical time constant), the bus's
                    energy e above the supply's level falls by p (the supply tops it up at e = 0 and takes nothing
                    back) and rises by -p while braking charges it, up to e_max = C (V_max^2 - V_n^2) / (2 J); there
                    the drive's over-voltage control withholds any braking that would charge it (u = 0; a braking
                    beyond b |q'|, the winding dissipating all, is applied): the joint coasts into its turning points
                    and overshoots them (drives' manuals: a decelerating load's kinetic energy charges the DC-link
                    capacitors, up to the over-voltage level unless a regeneration resistor takes it; a current limit
                    is flat in the power's sign, back_emf_servo's bound falls with the speed, mesh_friction_servo's
                    gear brakes harder: none lets the drive accelerate and not brake); C 100-220 uF (small 24 V drives),
                    V_max 27-28 V (the over-voltage control's level, under a 30-32 V trip), J 1.2e-3 kg m^2 (bar, hub
                    and plate's 6e-4 and as much again of rotor through the gear): e_max 6.4-19 rad^2/s^2, against the
                    joint's kinetic energy per inertia (A_p w)^2 / 2 of 25-170 at the runs' 8-12 deg and ratios
                    1.6-2.8; b 100-200 1/s (tau_m 5-10 ms), w_c / 2 pi 10-20 Hz (current_limited_servo's cascade);
                    weak end (220 uF, 28 V, 100 1/s, 20 Hz): joint 4 x1.012, -0.1 deg, omega_B 125.8 -> 127.3 deg/s,
                    amplitude 2.91 mm; strong end (100 uF, 27 V, 200 1/s, 10 Hz): x1.495, -30 deg, omega_B 131.5
                    deg/s, amplitude 3.63 mm, the sheet's centre at most 13.9 mm off (A_p 12: omega_B 15.5 deg/s, 19.2
                    mm off, on the plate)
  gear_ratio_servo  joint 4 on a small gearmotor whose exact ratio is not its nominal one, the drive given the nominal:
                    every motor tracks its command exactly (the fed-forward cascade), joint 4's output turns scale =
                    G_nominal / G_exact x the command, read by the output's encoder (the joint states show it): a
                    static gain of the transmission, no lag, the same at every frequency and amplitude
                    (inertia_mismatch_servo's gain changes with the frequency and carries a phase); |scale - 1| 1-4 %,
                    either sign (Pololu's micro metal gearmotors: the nominal 50:1 is 51.45:1, 2.9 %, 1000:1 is
                    986.41:1, 1.4 %, 30:1 is 29.86:1, 0.5 %; a belt stage's 24-tooth pulley taken for 25, 4 %); weak end
                    (x0.99 / x1.01): omega_B 125.8 -> 125.1 / 126.4 deg/s, amplitude 2.88 mm; strong end (x0.96 /
                    x1.04): omega_B 122.2 / 128.8 deg/s (A_p 12: 137.3 / 140.5), amplitude 2.86 / 2.89 mm
  bell_bond_adhesion
                    kinetic bonds (Bell's thermally activated rupture; the kinetic theory of soft adhesion of
                    Schallamach and Chaudhury): at each contact point a bonded share n, forming while the point touches,
                    n' = k_on (1 - n), stretched by the gap h once the point is lifted, pulling F0 n h / h_s per tile
                    and rupturing at Bell's rate, n' = -k0 exp(h / h_beta) n (a bond's lifetime falls e-fold every
                    h_beta of stretch); unstretched bonds pull nothing (no pull at rest), a lift at a speed u peaks at
                    h* = h_beta W(u / (k0 h_beta)) (W Lambert's: Evans and Ritchie's rupture force, growing with the log
                    of the loading rate), a slow lift lets the bonds go, a point held lifted loses them in time
                    (rate_dependent_adhesion's strength is a power of the peel speed at contact, cohesive_adhesion's a
                    fixed traction-separation law: neither lets go of a held load in time); F0 0.5-2 x the tile's
                    weight (as the other films), h_s 50-150 um (the stretch at which full bonds pull F0: the strands
                    drawn from a soft surface), h_beta 15-40 um, k0 1-10 1/s (an unloaded bond's lifetime 0.1-1 s),
                    k_on 50-200 1/s (a touching point bonds within 5-20 ms): the peak pull of a 10 mm/s lift 0.1-5 x
                    the weight; weak end (0.5, 150 um, 15 um, 10 1/s, 50 1/s): omega_B 125.8 -> 125.0 deg/s, amplitude
                    2.87 mm; strong end (2, 50 um, 40 um, 1 1/s, 200 1/s): omega_B 72.0 deg/s (A_p 12: 78.3),
                    amplitude 2.63 mm (its y part 0.49 mm), on the plate
  derjaguin_friction
                    Derjaguin's two-term friction of a tacky soft solid: the molecular attraction across the contact
                    adds an adhesive load N0 to the load N, the stick and slip caps mu_s, mu_k x (N + N0) at every
                    contact point in contact (a quarter of N0 at each), no pull added to the normal force: a friction
                    at a vanishing load, a ratio F / N that falls with the load as 1 + N0 / N (load_dependent_mu's falls
                    as a power and vanishes with the load, ploughing_friction's grows with it, wet_film_friction's
                    added shear is viscous); N0 0.2-0.8 x the tile's weight (the adhesion forms' pulls are 0.3-3 x the
                    weight, normal to the plate; here tangential: a resting tile held 1.2-1.8 x as hard, a barely
                    touching edge gripping); weak end (0.2): omega_B 125.8 -> 128.7 deg/s, amplitude 2.86 mm, the
                    sheet's centre at most 3.6 mm off; strong end (0.8): omega_B 135.0 deg/s (A_p 12: 139.1, nominal
                    138.9), amplitude 2.84 mm, at most 3.7 mm off
  seal_drag_torsion the bar's torsion (stiffer than torsion_kv's: bar, hub and coupling at 30-50 Hz), its plate end
                    dragged by a Coulomb torque on the plate's own roll (the bar run through a lip-sealed bushing near
                    the plate, a washdown guard's seal): Theta_p'' = -w_c^2 (Theta_p - Theta_j) - 2 zeta w_c (Theta_p'
                    - Theta_j') - a_f sgn(Theta_p'), the plate held (Theta_p' = 0) while the bar's torque on it stays
                    within a_f; sliding, the bar carries the drag, the plate a_f / w_c^2 behind the joint; at each
                    reversal the plate stays put until the joint has turned back by 2 a_f / w_c^2, then springs after
                    it, ringing at f_c: a lost motion invisible to the encoders, the friction against the ground
                    (jenkins_mount's slip is within the clamp, keyed_hub_play's a clearance, grommet_mount's loss
                    rate-independent, all in the twist); f_c 30-50 Hz, zeta 0.02-0.05 (metal), a_f 50-200 rad/s^2 (a
                    lip seal's 0.03-0.12 N m on a 15-25 mm bar over the 6e-4 kg m^2 of bar, hub and plate): a lost
                    motion of 1-11 mrad; weak end (50 Hz, 0.05, 50 rad/s^2): omega_B 125.8 -> 132.7 deg/s (the bare
                    mode: 129.1), amplitude 2.89 mm; strong end (30 Hz, 0.02, 200 rad/s^2): omega_B 170.6 deg/s (the
                    bare mode: 135.5), amplitude 3.10 mm, the sheet's centre at most 6.8 mm off (A_p 12: omega_B 283.9
                    deg/s, 18.5 mm off, on the plate)
  specular_glare_pose
                    a co-axial light's highlight on the glossy (wet or fatty) sheet: where the surface faces the
                    camera within the gloss lobe's half-width beta, about the point of the plate's plane nearest the
                    world-fixed camera (its foot, (dx - X, dy cos Theta + H sin Theta) in the plate's frame, swept
                    across the sheet by the plate's roll), the image saturates and drops out of the object's colour
                    mask, whose centroid the pipeline reports as the position (the highlight's radius H tan beta); the
                    yaw (the tiles' edges, the mark) unaffected, stamped at the exposure: the position pushed away from
                    the highlight while it crosses the sheet, by the lost area's share of its offset (the object's own
                    pixels lost with the plate's pose: lens_distortion_pose moves the points, held_pose_dropouts
                    loses whole frames); 60, 90 or 120 fps, the camera 0.18-0.3 m above the plate (config/camera.yaml:
                    0.21 m) and within 20 mm of its centre, beta 1-3 deg (the specular lobe of a wet or oily surface):
                    a highlight of 3-16 mm radius; weak end (120 fps, 0.18 m, centred, 1 deg): omega_B unchanged
                    (125.8 deg/s), amplitude 2.88 -> 2.82 mm (its y part 0.97 -> 0.80 mm), the pose's error 0.10 mm
                    rms; strong end (60 fps, 0.3 m, 20 / 20 mm off, 3 deg): amplitude 4.26 mm, the error 3.4 mm rms
                    (A_p 12: 3.03 -> 3.60 mm)
  plane_parallax_pose
                    a world-fixed camera whose pipeline puts the object's image into the plate's frame through the plate
                    plane's homography (from the board on the plate), corrected to an assumed height z_a of the
                    object's top: each tile's top face (its centre raised by its resting height: 2.5 mm up at rest)
                    seen along its viewing ray onto the plane z = z_a, P' = C + (P - C)(C_z - z_a) / (C_z - z), C the
                    camera in the plate's frame: the points scaled about the camera's foot by (H - z_a) / (H - z), a
                    foot the plate's roll moves by H Theta (a y error of about (z - z_a) Theta in phase with the roll),
                    a lifted tile's more (a 3-D geometry error: lens_distortion_pose's map is fixed in the plate's
                    plane, stale_transform_pose's transform is of the wrong time); 60, 90 or 120 fps, the camera
                    0.18-0.35 m above the plate and 0-150 mm off its centre at a drawn angle (beside the arm, looking
                    obliquely), z_a 0-2 mm (the object's thickness configured for a thinner slice, or no correction);
                    weak end (120 fps, 0.35 m, overhead, z_a 2 mm): omega_B unchanged (125.8 deg/s), amplitude 2.88 ->
                    2.80 mm (its y part 0.97 -> 0.72 mm), the pose's error 0.15 mm rms; strong end (60 fps, 0.18 m, 150
                    mm off, z_a 0): amplitude 2.73 mm (its y part 0.34 mm), the error 2.7 mm rms, the sheet's centre
                    seen at most 5.7 mm off (A_p 12: 3.03 -> 2.58 mm)
  cracked_sheet     (outside) a slice cracked in from its rim (a cold, brittle cheese slice bent as it was handled, a
                    dough sheet torn part way): the joints (compression, bending, shear) between the tiles either side
                    of a straight crack removed, the crack running from beyond the rim at a drawn angle towards the
                    centre, 0.3-0.8 of the sheet's diameter long, up to 5 mm off the diameter; every tile kept (mass,
                    contact and the joints elsewhere unchanged): its two lips free to open, slide and bend apart
                    (torn_sheet's, ring_sheet's and oval_sheet's tiles are missing; ObjectConfig's sheet is whole);
                    weak end (0.3, at 0.3 / 2.0 rad): omega_B 125.8 -> 123.3 / 121.6 deg/s, amplitude 2.86 / 2.88 mm,
                    the sheet's centre at most 3.4 / 5.9 mm off; strong end (0.8): omega_B 112.5 / 120.7 deg/s (A_p 12,
                    at 0.3 rad: 133.2), amplitude 2.85 / 2.88 mm, at most 4.8 / 6.7 mm off
fresh18 (written after fresh17, blind to the diagnosis' code and results; fresh17's protocol with another run seed:
ratio 2.0, the reality with and without the form, same seeds, no +-3 % perturbation, 1.2 s runs fitted from 0.5 s on,
A_p 10 deg: nominal omega_B 125.4 deg/s, cycle amplitude 2.87 mm (its y part 0.97 mm), the sheet's centre at most 3.9 mm
off the plate's; the strong ends also at A_p 12 deg (nominal 137.8 deg/s, 3.01 mm, at most 4.1 mm off); for the servos
the fundamental gain and phase of joints 2 and 4 against the ideal arm's (at the nominal pose the plate's X moves with
joint 2 alone, joint 1 moves the wrist across the bar); for the sensing forms the pose's error at its stamp, rms)
  independent_joint_servo
                    joints 1-2 each on its own drive's loop, tuned on its own axis' inertia at the nominal pose, on an
                    arm whose inertia couples them (decentralised control, no model-based feed-forward): u_j = J^_j
                    (x_j'' + 2 w_c (x_j' - q_j') + w_c^2 (x_j - q_j)), J^ = diag M(q_0), M(q) q'' + c(q, q') = u for the
                    planar 2-link arm (rods, joint 2's drive and the wrist point masses: M11 = a + 2 b cos q2 + J_r1,
                    M12 = d + b cos q2, M22 = d + J_r2, c the Coriolis and centrifugal terms of b sin q2), joint 3
                    passive on its guide (-(q1 + q2)), joint 4 exact: each loop alone would track its axis exactly, the
                    other joint's acceleration throws it through M12 (inertia_mismatch_servo's and the cascades' errors
                    are each joint's own); links 0.3-0.8 kg (0.3 m aluminium tubes with their covers), joint 2's drive
                    at the elbow 0.3-0.8 kg, the wrist (joint 3's bearing and guide carriage, joint 4's motor, bar, hub
                    and plate) 0.8-2 kg, each joint's rotor through its gear (G^2 J_m: 50-120:1 on 5-10e-6 kg m^2)
                    0.02-0.12 kg m^2, w_c / 2 pi 15-30 Hz (a stiff tuning for 8-14 Hz motions): M12 / M11 0.26-0.37, M12
                    / M22 0.46-1.03 at the ends; weak end (0.3, 0.3, 0.8 kg, 0.12 kg m^2, 30 Hz): joint 2 x0.982, +0.7
                    deg (joint 1 x0.959, +1.7 deg), omega_B 125.4 -> 124.9 deg/s, amplitude 2.82 mm; strong end (0.8,
                    0.8, 2 kg, 0.02 kg m^2, 15 Hz): joint 2 x0.925, +7.4 deg (joint 1 x0.910, +11.6 deg), omega_B 127.8
                    deg/s (A_p 12: 136.8), amplitude 2.65 mm
  gain_switching_servo
                    a drive's gain switching by speed (a lower 'stop' gain near standstill, set to quiet the motor and
                    its settling at the reversals): the position loop with the velocity fed forward on a first-order
                    velocity loop, q'' = w_v (x' + k (x - q) - q'), k relaxing over the switching time t_sw towards k_hi
                    = w_v / n_p while |x'| >= v_th, towards r k_hi below: the loop softens twice a cycle, at the turning
                    points, where the error from the motion's acceleration peaks (the fixed-gain cascades' errors have
                    no third harmonic; this one's has); f_v 60-120 Hz (joints 1-3), 80-150 Hz (joint 4), n_p 3-5, r
                    0.2-0.5, v_th 0.05-0.3 rad/s (joints 1-3; joint 2 moves at up to 0.95 rad/s) and 1-4 rad/s (joint 4:
                    9-36 % of its 11 rad/s), t_sw 2-10 ms (drives' gain-switching times); weak end (120 / 150 Hz, 3,
                    0.5, 0.05 / 1 rad/s, 10 ms): joint 2 x1.021, -0.3 deg, joint 4 x1.014, -0.1 deg (the high gain alone
                    x1.020, -0.2 deg and x1.013, -0.1 deg), omega_B 125.4 -> 127.8 deg/s, amplitude 2.94 mm; strong end
                    (60 / 80 Hz, 5, 0.2, 0.3 / 4 rad/s, 2 ms): joint 2 x1.107, -5.5 deg, joint 4 x1.081, -3.2 deg (the
                    high gain alone x1.088, -4.2 deg and x1.060, -2.0 deg), omega_B 133.1 deg/s (A_p 12: 146.0),
                    amplitude 3.22 mm
  edge_meniscus_adhesion
                    a slice on a wet plate (rinsed, or the brine a slice sweats): the water wicks up its cut edge and a
                    meniscus all round the sheet's perimeter pulls the edge down by its capillary line force gamma (1 +
                    cos theta) per unit length, shrinking linearly as the edge rises out of it and gone at the
                    meniscus' height on a wall, h_m = l_c sqrt(2 (1 - sin theta)), l_c = sqrt(gamma / (rho g)) the
                    capillary length: on each exposed side of a rim tile (no neighbour there: 10 mm of the edge, half
                    at each of its two contact points there), nothing inside the sheet (the films of the other forms
                    pull over the contact's area, patchy_adhesion's over a patch of the plate; this one along the
                    sheet's own edge only, with a millimetre's reach); gamma 0.04-0.07 N/m (water with the fat and
                    proteins a cheese sweats), theta 30-70 deg: 0.2-0.5 x the tile's weight per exposed side, h_m
                    0.7-2.7 mm; weak end (0.04 N/m, 70 deg): omega_B 125.4 -> 117.4 deg/s, amplitude 2.80 mm; strong end
                    (0.07 N/m, 30 deg): omega_B 97.7 deg/s (A_p 12: 118.7), amplitude 2.62 mm (its y part 0.60 mm), on
                    the plate
  hysteresis_friction
                    a soft sheet's hysteresis friction on a textured plate (Grosch: the underside, deformed by the
                    plate's asperities at the frequency v / lambda, dissipates most where that frequency meets its loss
                    peak): mu_k(v) = mu_k + a exp(-(log10(v / v_p))^2 / (2 w^2)), a bell in the log of the slip speed
                    (the Stribeck forms fall with the speed, log_strengthening rises without bound; this one rises to a
                    peak and falls back), the stick cap at least mu_k(v); a 0.1-0.3 (the hysteresis share of a soft
                    solid's friction on a bead-blasted or brushed blade), v_p 10-100 mm/s (asperity wavelengths 0.1-0.5
                    mm against a loss peak at 100-200 Hz), w 0.6-1 decade (1.4-2.4 decades at half height, as broad as
                    viscoelastic loss peaks); weak end (0.1, 10 mm/s, 0.6): omega_B 125.4 -> 126.2 deg/s, amplitude
                    2.84 mm; strong end (0.3, 100 mm/s, 1): omega_B 122.5 deg/s (A_p 12: 125.8), amplitude 2.55 mm
  slack_belt_torsion
                    the bar rolled by joint 4's motor through a timing belt (the motor beside the bar, its encoder on
                    the motor's pulley): the belt's two spans, each stretched by the torque it carries, until the slack
                    span's installation tension T0 is used up and it goes slack (beyond the twist phi_s = T0 / (k_s r)),
                    the taut span alone carrying the load from there: phi'' + r(phi, phi') = -Theta_joint'', r = w_0^2
                    phi + 2 zeta w_0 phi' within +-phi_s, half the stiffness and damping beyond (the force continuous),
                    Theta_plate = Theta_joint + phi: a softening spring without hysteresis (hardening_mount hardens,
                    keyed_hub_play is free inside its clearance, jenkins_mount slips with a friction loop); w_0 =
                    sqrt(2 k_s r^2 / I), f_0 30-50 Hz (spans of 100-200 mm of a 6 mm glass-corded belt, EA ~30 kN, on
                    a 10-12 mm pulley, I the bar's, hub's and plate's 7e-4 kg m^2), zeta 0.04-0.1 (rubber belts), phi_s
                    2-15 mrad (T0 3-50 N: a slack to a properly tensioned belt; the motion's peak torque, 0.5 N m,
                    against 2 T0 r = 0.06-1.2 N m); weak end (50 Hz, 0.1, 15 mrad): omega_B 125.4 -> 128.9 deg/s,
                    amplitude 2.89 mm; strong end (30 Hz, 0.04, 2 mrad): omega_B 140.9 deg/s (the belt kept taut:
                    134.9), amplitude 3.03 mm, the sheet's centre at most 10.5 mm off (A_p 12: omega_B 195.6 (taut:
                    141.5), at most 22.9 mm off, on the plate); 25 Hz walked the sheet off the plate at A_p 12
  offset_tag_pose   the sheet's pose from a fiducial tag (a small printed AprilTag or ArUco label, the usual way to
                    track a slice that carries no mark) stuck on it by hand: the tag's centre 2-8 mm off the sheet's at
                    a drawn angle, its axes turned by +-(1-5) deg, its pose reported as the sheet's; the tag carried by
                    the tiles under it (their rigid fit weighted by the tag's area on each: a 15-20 mm label on 4-9
                    tiles): the position off by a body-fixed offset turning with the spin, R(yaw) d, the yaw by a
                    constant, and the tiles under the tag followed, not the sheet's fit (camera_scale_error scales and
                    turns the positions about the plate's centre, lens_distortion_pose maps them in the plate's plane:
                    neither turns with the sheet); 60, 90 or 120 fps, stamped at the exposure; weak end (120 fps, 2 mm,
                    20 mm, 1 deg): omega_B unchanged (125.4 deg/s), amplitude 2.87 -> 2.86 mm (its y part 0.97 -> 0.87
                    mm), the pose's error 2.0 mm rms; strong end (60 fps, 8 mm, 15 mm, 5 deg): amplitude 2.88 mm (its y
                    part 0.88 mm), the error 8.0 mm rms, the sheet's centre seen at most 10.4 mm off
  coarse_clock_pose each frame stamped on arrival (L 0-10 ms after the exposure: readout and transfer) by a clock that
                    reads in coarse ticks, the stamp the last tick before it: a microcontroller's millisecond (a
                    trigger box), a Linux kernel's jiffy at HZ = 250 or 100 (4, 10 ms: a driver stamping from jiffies),
                    Windows' default 64 Hz timer (15.6 ms: a camera PC's time.time()); the ticks' phase drawn: a stamp
                    error in (L - q, L], sweeping the whole tick as the frame rate beats with the clock (frame_latency's
                    jitter is random, resampled_pose republishes held frames at its own ticks; this one moves the
                    stamps only); 50 or 60 fps (frames longer than the coarsest tick: the stamps still increase); weak
                    end (60 fps, 1 ms, L 0): omega_B unchanged (125.4 deg/s), amplitude 2.87 -> 2.89 mm, the pose's
                    error at its stamp 0.07 mm rms; strong end (50 fps, 15.6 ms, 10 ms): omega_B 125.6 deg/s, amplitude
                    2.70 mm, the error 0.51 mm rms (A_p 12: 3.01 -> 2.82 mm)
  crusted_sheet     (outside) a sheet with a crust (a pizza base's rim, a slice's rind): its rim tiles (the 20 on the
                    sheet's edge, a 10 mm band) 1 + c x as thick as the rest, so 1 + c x as heavy (the sheet's mass
                    kept: the inner tiles lighter) and, in the joints between two rim tiles, 1 + c x as stiff in the
                    plane and (1 + c)^3 x in bending (a plate's stiffness ~ d and d^3), a joint between a rim tile and
                    an inner one its two half-length springs in series; geometry and contact kept (ObjectConfig has one
                    thickness, one tile mass and one k_b; lopsided_sheet's mass varies across the sheet, ring_sheet has
                    no centre, skinned_sheet's stiffness goes by the bend's sign); c 0.5-1.5 (a rim 1.5-2.5 x the
                    base's thickness: 48-61 % of the mass, its bending 3.4-16 x); weak end (0.5): omega_B 125.4 -> 125.9
                    deg/s, amplitude 2.86 mm; strong end (1.5): omega_B 126.0 deg/s (A_p 12: 137.8 -> 135.8), amplitude
                    2.85 mm; the crust matters more away from ratio 2.0: at 1.6 (nominal 68.7 deg/s) 69.7 / 71.4, at
                    2.4 (nominal 205-209 over three seeds) 176-185 at 1.5
fresh19 (written after fresh18, blind to the diagnosis' code and results; fresh18's protocol with another run seed:
ratio 2.0, the reality with and without the form, same seeds, no +-3 % perturbation, 1.2 s runs fitted from 0.5 s on,
A_p 10 deg: nominal omega_B 125.6 deg/s, cycle amplitude 2.87 mm (its y part 0.97 mm), the sheet's centre at most 4.2 mm
off the plate's; the strong ends also at A_p 12 deg (nominal 137.1 deg/s, 3.02 mm, at most 3.8 mm off); for the servos
the fundamental gain and phase of joints 2 and 4 against the ideal arm's; for the sensing forms the pose's error at its
stamp, rms)
  feedforward_filter_servo
                    the fed-forward cascade (current_limited_servo's) whose velocity and acceleration feed-forwards pass
                    the drive's first-order feed-forward filters (set to smooth the noise of set-points differentiated
                    in the drive: drives' velocity and torque pre-control filter times): q'' = a_f + 2 w_c (v_f - q') +
                    w_c^2 (x - q), v_f = x' / (1 + s T_v), a_f = x'' / (1 + s T_a): H = (s^2 / (1 + s T_a) + 2 w_c s /
                    (1 + s T_v) + w_c^2) / (s^2 + 2 w_c s + w_c^2), the late torque feed-forward overshooting while it
                    lags (|H| > 1, a negative phase), a parabola a t^2 / 2 followed 2 a T_v / w_c behind whatever T_a
                    (inertia_mismatch_servo's feed-forward is mis-scaled, not late; velocity_filter_servo filters the
                    feedback, reference_smoothing_servo the position); T_v 0.5-2 ms, T_a 1-4 ms, w_c / 2 pi 10-20 Hz;
                    weak end (20 Hz, 0.5 ms, 1 ms): joints 2 and 4 x1.025, -0.7 deg, omega_B 125.6 -> 130.0 deg/s,
                    amplitude 2.96 mm; strong end (10 Hz, 2 ms, 4 ms): x1.116, -7.9 deg, omega_B 145.2 deg/s (A_p 12:
                    152.3), amplitude 3.26 mm, the sheet's centre at most 4.7 mm off (A_p 12: 6.4)
  viscous_gear_servo
                    the fed-forward cascade on joints whose gears' viscous friction it does not compensate (a drive's
                    friction feed-forward identified warm, run cold: a gear's no-load running torque, largely viscous,
                    rises 2-4 x from its running temperature to a cold start): q'' = u - b q', u the cascade's, b = B /
                    J the viscous coefficient over the joint's inertia: H = (s^2 + 2 w_c s + w_c^2) / (s^2 + (2 w_c + b)
                    s + w_c^2), a constant speed v followed b v / w_c^2 behind (friction_comp_servo's, dob_servo's and
                    mesh_friction_servo's joint frictions are Coulomb, dragging_brake_servo's a stiction); b 8-25 1/s on
                    joints 1-3 (3-10 N m s/rad over the distal arm's 0.4 kg m^2: a size-20 harmonic drive's running
                    torque at its output), 4-12 1/s on joint 4 (5-14 mN m s/rad over its 1.2e-3 kg m^2 with the rotor: a
                    small planetary gearhead's), w_c / 2 pi 10-20 Hz; weak end (20 Hz, 8 / 4 1/s): joint 2 x0.979, -0.9
                    deg, joint 4 x0.990, -0.4 deg, omega_B 125.6 -> 122.3 deg/s, amplitude 2.82 mm; strong end (10 Hz,
                    25 / 12 1/s): joint 2 x0.831, joint 4 x0.911, 0.0 deg (at w = w_c the phase is nil), omega_B 102.1
                    deg/s (A_p 12: 116.3), amplitude 2.33 mm
  pinned_bridge_adhesion
                    capillary bridges (brine or melted fat between the underside's asperities and the plate, as
                    pendular_bridge_adhesion's) whose contact lines pin on the plate's roughness (contact-angle
                    hysteresis): at each contact point a bridge made at touch-down, its line advancing, pulling F0 (c_a
                    + (1 - c_a) s) (1 - h / h_r) per tile up to its rupture at h_r, s in [0, 1] the line's state moved
                    by the point's separation over h_pin (separating, the pinned line's angle falls to the receding one,
                    s -> 1; closing, it rises to the advancing one, s -> 0; at rest it holds), c_a = cos theta_a / cos
                    theta_r: at the same gap the pull is larger opening than closing, a rate-independent hysteresis loop
                    in the normal direction (adhesion_meniscus' pull is a function of the gap, rate_dependent_adhesion's
                    of the speed, cohesive_adhesion's damage is irreversible); F0 0.4-1.2 x the tile's weight
                    (receding), theta_a 60-85 deg, theta_r 10-40 deg (water and brine on steel or aluminium), c_a
                    0.09-0.65, h_pin 10-40 um (the bridges' height between asperities), h_r 0.1-0.4 mm; weak end (0.4,
                    85 / 10 deg, 40 um, 0.1 mm): omega_B 125.6 -> 120.6 deg/s (the receding pull throughout, unpinned:
                    118.4), amplitude 2.81 mm; strong end (1.2, 60 / 40 deg, 10 um, 0.4 mm): omega_B 60.7 deg/s
                    (unpinned: 40.1; A_p 12: 96.8), amplitude 1.72 mm (its y part 0.33 mm), on the plate
  hersey_friction   a lubricated contact in the mixed regime (an oiled peel, the fat a warm slice sweats): the Stribeck
                    curve in its own variable, the Hersey number eta v / p, the film's pressure carrying a share of a
                    contact point's load that grows with its slip speed over its load: mu_k (1 - r (1 - exp(-v N0 / (v_t
                    N)))), N the point's load, N0 its resting one (a quarter of the tile's weight), v_t the transition
                    speed at N0, the static cap mu_s kept (boundary friction at rest): a lightly loaded point (a lifting
                    rim) slides on its film at a lower speed than a pressed one (the Stribeck forms fall with the speed
                    alone, from mu_s to mu_k; wet_film_friction adds a viscous shear; load_dependent_mu's and
                    derjaguin_friction's ratios go with the load, not the speed); r 0.3-0.6 (a film's friction 40-70 %
                    of the boundary's), v_t 10-60 mm/s (the slip speeds of these runs 1-300 mm/s); weak end (0.3, 60
                    mm/s): omega_B 125.6 -> 120.7 deg/s, amplitude 2.92 mm, the sheet's centre at most 5.7 mm off;
                    strong end (0.6, 10 mm/s): omega_B 104.5 deg/s (A_p 12: 142.3), amplitude 3.00 mm, at most 12.1 mm
                    off (A_p 12: 9.7)
  hub_end_float     the plate's hub on the bar with an end float (a circlip's or a cross pin's axial play, a hub sliding
                    along its key): the hub free to slide along the bar within +-delta, held by the bore's friction mu_b
                    g (the plate's weight on its bore) until the bar's acceleration along it passes that, stopped at its
                    shoulder or circlip by a linear contact of frequency f_s and coefficient of restitution e (zeta from
                    e = exp(-zeta pi / sqrt(1 - zeta^2))): u'' = -X_joint'' - mu_b g sgn u' - stop(u, u'), X_plate =
                    X_joint + u, invisible to the encoders; each half cycle the hub is thrown across its float as the
                    acceleration rises past mu_b g, knocks on the stop near X's extreme and rests there, the plate's X
                    swing larger by about delta (keyed_hub_play's clearance is in roll and frictionless,
                    arm_axial_mode's X mode linear); delta 0.1-0.3 mm (a float of 0.2-0.6 mm), mu_b 0.1-0.3 (steel on
                    steel, greased to dry), f_s 300-800 Hz (0.9-6e6 N/m on the plate and hub's 0.25 kg), e 0.3-0.7; weak
                    end (0.1 mm, 0.1, 300 Hz, 0.3): omega_B 125.6 -> 125.9 deg/s, amplitude 2.94 mm, the sheet's centre
                    at most 5.7 mm off; strong end (0.3 mm, 0.3, 300 Hz, 0.3): omega_B 134.1 deg/s (A_p 12: 144.3),
                    amplitude 3.10 mm, at most 5.6 mm off (A_p 12: 7.7)
  frame_counter_pose
                    a recorder or driver that stamps each frame from its index at the camera's nominal frame rate,
                    counted from the first frame's arrival (a video container's fixed frame rate, a driver's frame count
                    times the nominal period), the camera running at its own rate, off the nominal by eps (a sensor's
                    line and frame timing giving 59.1 or 60.6 fps in its "60 fps" mode; NTSC's 1000 / 1001): the k-th
                    frame exposed at t_0 + k / (f (1 + eps)), stamped t_0 + L + k / f: a stamp error L + eps (t - t_0)
                    growing through the run, the time axis stretched by 1 + eps (the motion seen at w / (1 + eps),
                    omega_B / (1 + eps); coarse_clock_pose's stamp error is bounded by a tick, frame_latency's is a
                    constant with a jitter); 60, 90 or 120 fps, |eps| 0.3-1.5 % (either sign), L 5-20 ms (a USB camera's
                    arrival latency); weak end (120 fps, +-0.3 %, 5 ms): omega_B 125.6 -> 125.4 / 126.0 deg/s, amplitude
                    2.88 / 2.87 mm, the pose's error at its stamp 0.84 / 0.21 mm rms; strong end (60 fps, +-1.5 %, 20
                    ms): omega_B 124.3 / 127.3 deg/s, amplitude 2.81 / 2.80 mm, the error 2.94 / 0.63 mm rms (A_p 12,
                    +1.5 %: 3.10 mm rms)
  detect_track_pose a detect-and-track pipeline: the marker detector (slow: the board's fit and corner refinement) runs
                    on every n-th frame (f_det, n = fps / f_det, its phase drawn), in between a frame-to-frame tracker
                    (pyramidal Lucas-Kanade on the marker's corners) moves the pose by each frame's increment as it sees
                    it, kappa x the true one (optical flow's underestimate of fast, blurred displacements): the pose z_d
                    + kappa (z - z_d) from the last detection z_d, reset at each detection, stamped at the exposure: the
                    wobble seen kappa x between the resets, the spin's yaw falling behind in a saw-tooth
                    (held_pose_dropouts repeats a pose, kalman_tracker and ema_smoother filter it; no other form's error
                    resets periodically); 60, 90 or 120 fps, f_det 5-15 Hz, kappa 0.9-0.98; weak end (120 fps, 15 Hz,
                    0.98): omega_B unchanged (125.6 deg/s), amplitude 2.87 -> 2.81 mm (its y part 0.97 -> 0.94 mm), the
                    pose's error 0.05 mm rms; strong end (60 fps, 5 Hz, 0.9): omega_B 125.4 deg/s, amplitude 2.59 mm
                    (its y part 0.87 mm), the error 0.22 mm rms (A_p 12: 3.02 -> 2.71 mm, 0.24 mm rms)
  plastic_sheet     (outside) an elastoplastic slice (a cold cheese, a ham, a dense dough: bent, it stays bent): every
                    bending joint's spring k_b (phi - phi_p) held within +-k_b phi_y, its set phi_p following the bend
                    beyond (perfectly plastic, rate-independent; the damper c_b as before), from flat: the sheet takes a
                    set, and changes it, as it is bent and pressed back through the run (warped_sheet's set is fixed,
                    viscous_sheet's joints are elastic and damped, skinned_sheet's stiffer bent one way; ObjectConfig's
                    joints are elastic); phi_y 0.08-0.2 rad (a yield stress of 0.8-2 kPa over the joint's 10 x 2.5 mm
                    section, M_y = sigma_y w d^2 / 4, against the 0.1-0.3 rad the nominal sheet's joints bend: from 0.3
                    rad on nothing yields); weak end (0.2 rad): omega_B 125.6 -> 131.0 deg/s, amplitude 2.88 mm (its y
                    part 1.02 mm); strong end (0.08 rad): omega_B 133.5 deg/s (A_p 12: 151.4), amplitude 2.91 mm (its y
                    part 1.14 mm), the sheet's centre at most 5.4 mm off; the change is largest in between (0.15 rad:
                    149.8 deg/s) and small again below (0.05 rad: 125.5 deg/s, its y part 1.08 mm)
fresh20 (written after fresh19, blind to the diagnosis' code and results; fresh19's protocol with another run seed:
ratio 2.0, the reality with and without the form, same seeds, no +-3 % perturbation, 1.2 s runs fitted from 0.5 s on,
A_p 10 deg: nominal omega_B 125.3 deg/s, cycle amplitude 2.87 mm (its y part 0.96 mm), the sheet's centre at most 4.5 mm
off the plate's; the strong ends also at A_p 12 deg (nominal 136.9 deg/s, 3.00 mm, at most 6.9 mm off); for the servos
the fundamental gain and phase of joints 2 and 4 against the ideal arm's; for the sensing forms the pose's error at its
stamp, rms)
  chord_waypoint_servo
                    the motion sent to the trajectory controller as one trajectory of positions-only points every 1 /
                    f_w (a script or planner sampling the motion at its own step), the controller joining them by
                    straight lines in time (ros2_controllers' joint_trajectory_controller interpolates linearly when
                    the points carry no velocities), then the drive's first-order loop tau: the points are known in
                    advance, so the chords carry no delay (foh_lag's ramps and cubic_interpolated_servo's cubics follow
                    streamed set-points a period late; reference_smoothing_servo's window delays by half its length):
                    the fundamental x sinc^2(w / (2 f_w)), real, plus the chords' harmonics at k f_w +- f, the joint
                    velocity a staircase; f_w 40-100 Hz (points every 10-25 ms: 4-12 a cycle at 8-14 Hz), its phase
                    drawn, tau 1-3 ms; weak end (100 Hz, 1 ms): joints 2 and 4 x0.966, -3.6 deg, omega_B 125.3 -> 134.3
                    deg/s, amplitude 2.82 mm; strong end (40 Hz, 3 ms): x0.797, -10.7 deg, omega_B 75.7 deg/s (A_p 12:
                    136.9 -> 92.7), amplitude 2.19 mm (its y part 0.58 mm)
  dual_loop_servo   a dual-loop drive on a compliant gear: the position loop closed on the load-side encoder (the joint
                    state reported), the velocity loop on the motor's, the trajectory's velocity fed forward: q_m'' =
                    (1 + r) w_v (x' + (x - q_l) / tau - q_m') - r g, q_l'' = g, g = w_a^2 (q_m - q_l) + 2 zeta_g w_a
                    (q_m' - q_l') (two_mass_servo's loop is closed on the motor and its load lags or rings behind the
                    gear uncorrected; here the gear's resonance is inside the position loop, non-collocated: no error at
                    a constant speed, a resonant overshoot or lag at 8-14 Hz); f_a 25-50 Hz (joints 1-3) and 50-150 Hz
                    (joint 4) (two_mass_servo's gears), r 0.5-3, zeta_g 0.02-0.1, the velocity loop at f_v = (0.5-1) f_a
                    and tau = (4-8) / w_v (a non-collocated loop must be tuned below the anti-resonance: with f_v up to
                    1.5 f_a or tau down to 3 / w_v some draws were unstable; over the range the closed loop's relative
                    damping >= 0.05); weak end (50 / 150 Hz, f_v = f_a, 4, r 3, 0.1): joint 2 x1.125, -3.8 deg, joint 4
                    x1.017, -0.2 deg, omega_B 125.3 -> 131.5 deg/s, amplitude 3.26 mm; strong end (25 / 50 Hz, f_v = 0.5
                    f_a, 8, r 0.5, 0.02): joint 2 x1.003, -42.7 deg, joint 4 x1.088, -21.9 deg, omega_B 96.5 deg/s (A_p
                    12: 117.7), amplitude 2.98 mm, the sheet's centre at most 15 mm off at A_p 12
  smear_patch_adhesion
                    a sticky smear on part of the slice's underside (melted cheese or sauce that ran under it, a fat
                    glob): the tiles whose centres lie within a disc of the SHEET (radius 12-22 mm, 3-15 of the 52
                    tiles, centred within 15 mm of the sheet's centre) pull F0 per tile (a quarter at each point) while
                    their gap is below h_b, the rest none: the sticky spot moves and turns with the sheet
                    (patchy_adhesion's film is a disc of the plate, edge_meniscus_adhesion's along the sheet's rim, the
                    other films over every tile); F0 0.5-2 x the tile's weight, h_b 0.05-0.3 mm (as the other films);
                    weak end (0.5, 12 mm at 15 mm off centre, 0.05 mm): omega_B 125.3 -> 126.5 deg/s, amplitude 2.82
                    mm, the sheet's centre at most 9.6 mm off; strong end (2, 22 mm, centred, 0.3 mm): omega_B 110.8
                    deg/s (A_p 12: 127.5), amplitude 2.45 mm (its y part 0.83 mm)
  oily_patch_friction
                    an oily patch on part of the slice's underside (fat sweated out on one side, a brushed-on oil): the
                    tiles whose centres lie within a disc of the SHEET (radius 12-22 mm, centred within 15 mm of its
                    centre) slide at mu_s, mu_k x f, the rest at the nominal friction (floured_plate's patch is the
                    plate's, grain_friction's and nap_friction's friction turns with the sheet but covers all of it); f
                    0.4-0.7 (an oil film lowers a food's friction on steel by 30-60 %); weak end (0.7, 12 mm, 15 mm
                    off): omega_B 125.3 -> 122.8 deg/s, amplitude 2.88 mm; strong end (0.4, 22 mm, centred): omega_B
                    120.0 deg/s (A_p 12: 132.3), amplitude 2.94 mm
  coupling_torsion_chain
                    joint 4's motor joined to the bar by an elastomer jaw coupling, the bar twisting between its hub and
                    the plate: two torsional springs in series with the hub's inertia between them, I1 (Theta'' + y1'')
                    = -k1 y1 - c1 y1' + k2 (y2 - y1) + c2 (y2' - y1'), I2 (Theta'' + y2'') = -k2 (y2 - y1) - c2 (y2' -
                    y1'), Theta_plate = Theta_joint + y2 (invisible to the motor's encoder): two modes and an anti-
                    resonance between them (torsion_kv and the other mounts have one torsional mode; bar_coupled_modes
                    couples bending and torsion); w_c^2 = k1 / (I1 + I2) with f_c 28-45 Hz (a size 14-19 coupling's
                    spider, 20-60 N m/rad on the bar, hub and plate's ~7e-4 kg m^2), w_b^2 = k2 / I2 with f_b 60-100 Hz
                    (the bar and its clamp, the hub held), r = I1 / I2 0.3-1 (the coupling's hub and the bar's root
                    against the plate), zeta_c 0.05-0.15 (elastomer), zeta_b 0.01-0.04 (steel): the lower mode just
                    below f_c (26-43 Hz), the upper above f_b; f_c 20 Hz (a mode at 19 Hz) threw the sheet off the plate
                    at A_p 12; weak end (45 / 100 Hz, 0.3, 0.15, 0.04): omega_B 125.3 -> 131.0 deg/s, amplitude 2.91 mm
                    (its y part 1.10 mm); strong end (28 / 60 Hz, 1, 0.05, 0.01): omega_B 135.6 deg/s (A_p 12: 158.6),
                    amplitude 2.98 mm (its y part 1.35 mm), the sheet's centre at most 8.1 mm off (A_p 12: 17.8)
  camera_mount_sway a camera on a mast or boom on the arm's own table or trolley: the table recoils against the distal
                    arm's motion along the bar (its momentum, at 8-14 Hz above the table's sway on its feet or castors:
                    a free mass, b = -mu X), and the mast's first mode, base-excited by it, sways the camera, u'' + 2
                    zeta w_m u' + w_m^2 u = kappa X'' (kappa = gamma mu: mu the moving 1.5-3 kg over the 15-30 kg of
                    table, arm and mount, gamma 1.5-2 the tip's motion with its tilt seen at the plate); the scene seen
                    shifted by -u along the bar, stamped at the exposure (the pose's error follows the motion's
                    acceleration through a mode: no other sensing form is dynamic); 60, 90 or 120 fps, f_m 18-30 Hz (a
                    stiff aluminium-profile mast above the motion's band), zeta 0.01-0.05 (bolted aluminium), kappa
                    0.1-0.25; weak end (120 fps, 30 Hz, 0.05, 0.1): omega_B unchanged (125.3 deg/s), amplitude 2.87 ->
                    2.84 mm, the pose's error 0.02 mm rms; strong end (60 fps, 18 Hz, 0.01, 0.25): amplitude 2.57 mm,
                    the error 0.20 mm rms (A_p 12: 3.00 -> 2.72 mm)
  oblique_view_pose a camera looking at the plate obliquely (beside the arm, 10-25 deg off the plate's normal towards an
                    azimuth) whose pipeline maps the image to the plate by a scale only, as if it looked straight down:
                    under weak perspective (the 100 mm plate against the camera's distance) the plate's plane
                    foreshortened by cos(tilt) along the azimuth (1.5-9.4 %) and not across it, about the plate's
                    centre, stamped at the exposure (camera_scale_error's scale is the same in every direction,
                    lens_distortion_pose's map radial and non-linear, plane_parallax_pose's homography right for the
                    plate's plane); the layout's second moments being isotropic, the fitted yaw is the sheet's own;
                    60, 90 or 120 fps; weak end (120 fps, 10 deg along the bar): omega_B unchanged (125.3 deg/s),
                    amplitude 2.87 -> 2.83 mm, the pose's error 0.03 mm rms; strong end (60 fps, 25 deg): across the bar
                    amplitude 2.84 mm (its y part 0.87 mm), the error 0.06 mm rms; along it 2.63 mm, 0.16 mm rms (A_p
                    12: 3.00 -> 2.78 mm, 0.22 mm rms)
  topped_sheet      (outside) a topping on the slice (a pepperoni or salami slice, a mushroom, a dab of sauce): its mass
                    1-3 g (7-22 % of the 13.6 g sheet) spread evenly over the tiles within its disc, radius 12-18 mm (a
                    24-36 mm topping), centred within 10 mm of the sheet's centre: the sheet heavier, its centre of mass
                    off its middle, the tiles under the topping pressed harder (their own static overlap); geometry,
                    joints and contact law kept (heavier_sheet's mass is uniform, lopsided_sheet's a gradient with the
                    mass kept, crusted_sheet's at the rim; ObjectConfig has one tile mass); centred 25 mm off, 4 g walked
                    the sheet off the plate at A_p 12; weak end (1 g, 18 mm, centred): omega_B 125.3 -> 124.9 deg/s,
                    amplitude 2.86 mm; strong end (3 g, 12 mm, 10 mm off along the bar / across it): omega_B 125.7 /
                    118.9 deg/s (A_p 12: 137.0 / 130.1), amplitude 2.83 / 2.88 mm, the sheet's centre at most 10.5 /
                    16.0 mm off (A_p 12: 7.7 / 31.0)
outside the library (no library effect can stand for them; family "outside", stage object_dynamics unless given)
  softer_sheet      k_b x 0.3-0.5          lower_mu_s     mu_s x 0.6-0.8 (mu_k kept below it)
  heavier_sheet     mass x 1.3-1.6         plate_tilt     plate top surface tilted 1.5-4 deg about y
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np
from scipy import signal

from peel_ros.core.arm.kinematics import ArmConfig
from peel_ros.core.reality import SPLITS  # noqa: F401  (the splits FORMS draws on)

# form -> (family, stage, split)
FORMS = {
    "servo2_resonant": ("actuation", "actuation", "heldout"),
    "slew_limited": ("actuation", "actuation", "heldout"),
    "lag3": ("actuation", "actuation", "calibration"),
    "delay_jitter": ("actuation", "actuation", "calibration"),
    "adhesion_exp": ("adhesion", "object_dynamics", "calibration"),
    "adhesion_breakoff": ("adhesion", "object_dynamics", "heldout"),
    "torsion_kv": ("plate_compliance", "object_dynamics", "calibration"),
    "bar_bending": ("plate_compliance", "object_dynamics", "heldout"),
    "stribeck_lorentz": ("friction", "object_dynamics", "calibration"),
    "log_strengthening": ("friction", "object_dynamics", "heldout"),
    "load_dependent_mu": ("friction", "object_dynamics", "heldout"),
    "squeeze_film": ("air_drag", "object_dynamics", "heldout"),
    "frame_latency": ("sensing", "sensing", "calibration"),
    "rolling_shutter": ("sensing", "sensing", "heldout"),
    "softer_sheet": ("outside", "object_dynamics", "calibration"),
    "lower_mu_s": ("outside", "object_dynamics", "calibration"),
    "heavier_sheet": ("outside", "object_dynamics", "heldout"),
    "plate_tilt": ("outside", "object_dynamics", "heldout"),
    "backlash_lag": ("actuation", "actuation", "fresh"),
    "adhesion_meniscus": ("adhesion", "object_dynamics", "fresh"),
    "stribeck_exp": ("friction", "object_dynamics", "fresh"),
    "motion_blur": ("sensing", "sensing", "fresh"),
    "lighter_sheet": ("outside", "object_dynamics", "fresh"),
    "zoh_lag": ("actuation", "actuation", "fresh2"),
    "adhesion_power": ("adhesion", "object_dynamics", "fresh2"),
    "anisotropic_mu": ("friction", "object_dynamics", "fresh2"),
    "torsion_offset": ("plate_compliance", "object_dynamics", "fresh2"),
    "frame_drops": ("sensing", "sensing", "fresh2"),
    "stiffer_sheet": ("outside", "object_dynamics", "fresh2"),
    "foh_lag": ("actuation", "actuation", "fresh3"),
    "deadband_servo": ("actuation", "actuation", "fresh3"),
    "stepper_servo2": ("actuation", "actuation", "fresh3"),
    "cogging_servo": ("actuation", "actuation", "fresh4"),
    "gear_mesh_mode": ("actuation", "actuation", "fresh4"),
    "encoder_quantized_servo": ("actuation", "actuation", "fresh4"),
    "feedforward_servo": ("actuation", "actuation", "fresh5"),
    "friction_comp_servo": ("actuation", "actuation", "fresh5"),
    "bar_coupled_modes": ("plate_compliance", "object_dynamics", "fresh5"),
    "plate_rocking": ("plate_compliance", "object_dynamics", "fresh5"),
    "pid_torque_servo": ("actuation", "actuation", "fresh6"),
    "two_mass_servo": ("actuation", "actuation", "fresh6"),
    "adhesion_dwell": ("adhesion", "object_dynamics", "fresh6"),
    "kalman_tracker": ("sensing", "sensing", "fresh6"),
    "fibrous_sheet": ("outside", "object_dynamics", "fresh6"),
    "notch_cascade_servo": ("actuation", "actuation", "fresh7"),
    "dob_servo": ("actuation", "actuation", "fresh7"),
    "rate_dependent_adhesion": ("adhesion", "object_dynamics", "fresh7"),
    "dahl_friction": ("friction", "object_dynamics", "fresh7"),
    "ema_smoother": ("sensing", "sensing", "fresh7"),
    "camera_scale_error": ("outside", "sensing", "fresh7"),
    "warped_sheet": ("outside", "object_dynamics", "fresh7"),
    "delayed_digital_servo": ("actuation", "actuation", "fresh8"),
    "reference_smoothing_servo": ("actuation", "actuation", "fresh8"),
    "patchy_adhesion": ("adhesion", "object_dynamics", "fresh8"),
    "slip_weakening_friction": ("friction", "object_dynamics", "fresh8"),
    "hardening_mount": ("plate_compliance", "object_dynamics", "fresh8"),
    "butterworth_pose": ("sensing", "sensing", "fresh8"),
    "torn_sheet": ("outside", "object_dynamics", "fresh8"),
    "velocity_filter_servo": ("actuation", "actuation", "fresh9"),
    "pi_velocity_servo": ("actuation", "actuation", "fresh9"),
    "pressure_adhesion": ("adhesion", "object_dynamics", "fresh9"),
    "grain_friction": ("friction", "object_dynamics", "fresh9"),
    "bar_sway": ("plate_compliance", "object_dynamics", "fresh9"),
    "resampled_pose": ("sensing", "sensing", "fresh9"),
    "viscous_sheet": ("outside", "object_dynamics", "fresh9"),
    "plate_vibration": ("outside", "object_dynamics", "fresh9"),
    "zv_shaper_servo": ("actuation", "actuation", "fresh10"),
    "delayed_feedback_servo": ("actuation", "actuation", "fresh10"),
    "cohesive_adhesion": ("adhesion", "object_dynamics", "fresh10"),
    "wet_film_friction": ("friction", "object_dynamics", "fresh10"),
    "arm_axial_mode": ("plate_compliance", "object_dynamics", "fresh10"),
    "median_pose": ("sensing", "sensing", "fresh10"),
    "raised_plate": ("outside", "object_dynamics", "fresh10"),
    "spongy_contact": ("outside", "object_dynamics", "fresh10"),
    "current_limited_servo": ("actuation", "actuation", "fresh11"),
    "back_emf_servo": ("actuation", "actuation", "fresh11"),
    "triboelectric_adhesion": ("adhesion", "object_dynamics", "fresh11"),
    "ratchet_friction": ("friction", "object_dynamics", "fresh11"),
    "table_rocking": ("plate_compliance", "object_dynamics", "fresh11"),
    "extrapolated_pose": ("sensing", "sensing", "fresh11"),
    "off_centre_sheet": ("outside", "object_dynamics", "fresh11"),
    "theta_zero_offset": ("outside", "object_dynamics", "fresh11"),
    "windup_servo": ("actuation", "actuation", "fresh12"),
    "window_velocity_servo": ("actuation", "actuation", "fresh12"),
    "stefan_adhesion": ("adhesion", "object_dynamics", "fresh12"),
    "rate_state_friction": ("friction", "object_dynamics", "fresh12"),
    "wrist_pitch_modes": ("plate_compliance", "object_dynamics", "fresh12"),
    "ghk_predictor": ("sensing", "sensing", "fresh12"),
    "dished_plate": ("outside", "object_dynamics", "fresh12"),
    "skinned_sheet": ("outside", "object_dynamics", "fresh12"),
    "profiled_setpoint_servo": ("actuation", "actuation", "fresh13"),
    "valve_flow_servo": ("actuation", "actuation", "fresh13"),
    "clamped_cascade_servo": ("actuation", "actuation", "fresh13"),
    "yield_bridge_adhesion": ("adhesion", "object_dynamics", "fresh13"),
    "elliptic_friction": ("friction", "object_dynamics", "fresh13"),
    "jenkins_mount": ("plate_compliance", "object_dynamics", "fresh13"),
    "held_pose_dropouts": ("sensing", "sensing", "fresh13"),
    "slotted_plate": ("outside", "object_dynamics", "fresh13"),
    "oval_sheet": ("outside", "object_dynamics", "fresh13"),
    "mesh_friction_servo": ("actuation", "actuation", "fresh14"),
    "speed_scaled_servo": ("actuation", "actuation", "fresh14"),
    "slip_clutch_servo": ("actuation", "actuation", "fresh14"),
    "wiped_film_adhesion": ("adhesion", "object_dynamics", "fresh14"),
    "area_lag_friction": ("friction", "object_dynamics", "fresh14"),
    "keyed_hub_play": ("plate_compliance", "object_dynamics", "fresh14"),
    "stale_transform_pose": ("sensing", "sensing", "fresh14"),
    "ring_sheet": ("outside", "object_dynamics", "fresh14"),
    "backlash_link_servo": ("actuation", "actuation", "fresh15"),
    "dragging_brake_servo": ("actuation", "actuation", "fresh15"),
    "host_stall_servo": ("actuation", "actuation", "fresh15"),
    "wetting_adhesion": ("adhesion", "object_dynamics", "fresh15"),
    "nap_friction": ("friction", "object_dynamics", "fresh15"),
    "zener_bushing": ("plate_compliance", "object_dynamics", "fresh15"),
    "interpolated_tf_pose": ("sensing", "sensing", "fresh15"),
    "lopsided_sheet": ("outside", "object_dynamics", "fresh15"),
    "cubic_interpolated_servo": ("actuation", "actuation", "fresh16"),
    "dead_time_servo": ("actuation", "actuation", "fresh16"),
    "inertia_mismatch_servo": ("actuation", "actuation", "fresh16"),
    "pendular_bridge_adhesion": ("adhesion", "object_dynamics", "fresh16"),
    "ploughing_friction": ("friction", "object_dynamics", "fresh16"),
    "grommet_mount": ("plate_compliance", "object_dynamics", "fresh16"),
    "lens_distortion_pose": ("sensing", "sensing", "fresh16"),
    "floured_plate": ("outside", "object_dynamics", "fresh16"),
    "regen_bus_servo": ("actuation", "actuation", "fresh17"),
    "gear_ratio_servo": ("actuation", "actuation", "fresh17"),
    "bell_bond_adhesion": ("adhesion", "object_dynamics", "fresh17"),
    "derjaguin_friction": ("friction", "object_dynamics", "fresh17"),
    "seal_drag_torsion": ("plate_compliance", "object_dynamics", "fresh17"),
    "specular_glare_pose": ("sensing", "sensing", "fresh17"),
    "plane_parallax_pose": ("sensing", "sensing", "fresh17"),
    "cracked_sheet": ("outside", "object_dynamics", "fresh17"),
    "independent_joint_servo": ("actuation", "actuation", "fresh18"),
    "gain_switching_servo": ("actuation", "actuation", "fresh18"),
    "edge_meniscus_adhesion": ("adhesion", "object_dynamics", "fresh18"),
    "hysteresis_friction": ("friction", "object_dynamics", "fresh18"),
    "slack_belt_torsion": ("plate_compliance", "object_dynamics", "fresh18"),
    "offset_tag_pose": ("sensing", "sensing", "fresh18"),
    "coarse_clock_pose": ("sensing", "sensing", "fresh18"),
    "crusted_sheet": ("outside", "object_dynamics", "fresh18"),
    "feedforward_filter_servo": ("actuation", "actuation", "fresh19"),
    "viscous_gear_servo": ("actuation", "actuation", "fresh19"),
    "pinned_bridge_adhesion": ("adhesion", "object_dynamics", "fresh19"),
    "hersey_friction": ("friction", "object_dynamics", "fresh19"),
    "hub_end_float": ("plate_compliance", "object_dynamics", "fresh19"),
    "frame_counter_pose": ("sensing", "sensing", "fresh19"),
    "detect_track_pose": ("sensing", "sensing", "fresh19"),
    "plastic_sheet": ("outside", "object_dynamics", "fresh19"),
    "chord_waypoint_servo": ("actuation", "actuation", "fresh20"),
    "dual_loop_servo": ("actuation", "actuation", "fresh20"),
    "smear_patch_adhesion": ("adhesion", "object_dynamics", "fresh20"),
    "oily_patch_friction": ("friction", "object_dynamics", "fresh20"),
    "coupling_torsion_chain": ("plate_compliance", "object_dynamics", "fresh20"),
    "camera_mount_sway": ("sensing", "sensing", "fresh20"),
    "oblique_view_pose": ("sensing", "sensing", "fresh20"),
    "topped_sheet": ("outside", "object_dynamics", "fresh20"),
}
STAGES = ("actuation", "object_dynamics", "sensing")
TILE_WEIGHT_N = 13.6e-3 / 52 * 9.81
REGEN_BUS_V = 24.0              # regen_bus_servo: joint 4's drive's supply voltage
REGEN_INERTIA_KG_M2 = 1.2e-3    # the inertia it brakes: bar, hub and plate (6e-4), as much again of rotor via the gear
# coarse_clock_pose: the ticks of the clocks a frame may be stamped by (s): a microcontroller's millisecond, a Linux
# kernel's jiffy at HZ = 250 and 100, Windows' default 64 Hz timer
CLOCK_TICKS_S = (1e-3, 4e-3, 10e-3, 15.625e-3)


def forms(split: str | None = None, family: str | None = None, stage: str | None = None) -> list[str]:
    return [f for f, (fa, st, sp) in FORMS.items()
            if (split is None or sp == split) and (family is None or fa == family) and (stage is None or st == stage)]


def draw_params(form: str, rng: np.random.Generator) -> dict:
    """Parameters of one form, drawn in its documented range."""
    u = lambda a, b: float(rng.uniform(a, b))
    if form == "servo2_resonant":
        return dict(f_n_hz=[u(12, 30), u(12, 30)], zeta=[u(0.25, 0.6), u(0.25, 0.6)])
    if form == "slew_limited":
        return dict(tau_s=[u(1.5e-3, 4e-3), u(1.5e-3, 4e-3)], v_max_rad_s=[u(2.0, 4.0), u(10.0, 20.0)])
    if form == "lag3":
        return dict(tau_s=[u(1e-3, 3e-3), u(1e-3, 3e-3)])
    if form == "delay_jitter":
        return dict(delay_s=u(0.005, 0.030), jitter_sd_s=u(0.001, 0.003), jitter_hz=[u(2, 6) for _ in range(3)],
                    jitter_phase=[u(0, 2 * math.pi) for _ in range(3)])
    if form == "adhesion_exp":
        return dict(force_n=u(0.3, 3.0) * TILE_WEIGHT_N, length_m=u(5e-5, 3e-4))
    if form == "adhesion_breakoff":
        return dict(force_n=u(0.3, 3.0) * TILE_WEIGHT_N, length_m=u(5e-5, 4e-4))
    if form == "torsion_kv":
        return dict(f_c_hz=u(18, 35), zeta=u(0.02, 0.3))
    if form == "bar_bending":
        return dict(f_b_hz=u(18, 35), zeta=u(0.02, 0.08), e_m=u(0.003, 0.010), s=u(0.05, 0.15))
    if form == "stribeck_lorentz":
        return dict(v_s_m_s=u(0.005, 0.040))
    if form == "log_strengthening":
        return dict(beta=u(0.03, 0.10), v_ref_m_s=1e-3)
    if form == "load_dependent_mu":
        return dict(gamma=u(0.1, 0.3))
    if form == "squeeze_film":
        return dict(c_n_s_per_m=u(0.002, 0.010))
    if form == "frame_latency":
        return dict(fps=float(rng.choice([50.0, 60.0, 90.0, 120.0])), latency_s=u(0.010, 0.050),
                    jitter_sd_s=u(0.001, 0.004))
    if form == "rolling_shutter":
        return dict(readout_s=u(0.008, 0.025), latency_s=u(0.0, 0.020))
    if form == "softer_sheet":
        return dict(k_b_scale=u(0.3, 0.5))
    if form == "lower_mu_s":
        return dict(mu_s_scale=u(0.6, 0.8))
    if form == "heavier_sheet":
        return dict(mass_scale=u(1.3, 1.6))
    if form == "plate_tilt":
        return dict(tilt_deg=u(1.5, 4.0) * float(rng.choice([-1.0, 1.0])))
    if form == "backlash_lag":
        return dict(tau_s=[u(2e-3, 6e-3), u(2e-3, 6e-3)], play_frac=[u(0.03, 0.12), u(0.03, 0.12)])
    if form == "adhesion_meniscus":
        return dict(force_n=u(0.3, 3.0) * TILE_WEIGHT_N, length_m=u(1e-4, 5e-4))
    if form == "stribeck_exp":
        return dict(v_s_m_s=u(0.003, 0.030), delta=u(0.5, 2.0))
    if form == "motion_blur":
        return dict(fps=float(rng.choice([40.0, 60.0])), exposure_s=u(0.004, 0.016), latency_s=u(0.0, 0.030))
    if form == "lighter_sheet":
        return dict(mass_scale=u(0.6, 0.8))
    if form == "zoh_lag":
        return dict(update_hz=u(100.0, 250.0), hold_phase=u(0.0, 1.0), tau_s=[u(1e-3, 4e-3), u(1e-3, 4e-3)])
    if form == "adhesion_power":
        return dict(force_n=u(0.3, 3.0) * TILE_WEIGHT_N, length_m=u(2e-5, 1e-4))
    if form == "anisotropic_mu":
        return dict(a=u(0.15, 0.4))
    if form == "torsion_offset":
        return dict(f_c_hz=u(18, 35), zeta=u(0.03, 0.2), e_m=u(0.002, 0.008), r_g_m=u(0.030, 0.040))
    if form == "frame_drops":
        return dict(drop_p=u(0.05, 0.2), latency_s=u(0.005, 0.035), transport_mean_s=u(0.001, 0.005))
    if form == "stiffer_sheet":
        return dict(k_b_scale=u(2.0, 3.0))
    if form == "foh_lag":
        return dict(update_hz=u(100.0, 250.0), hold_phase=u(0.0, 1.0), tau_s=[u(1e-3, 4e-3), u(1e-3, 4e-3)])
    if form == "deadband_servo":
        return dict(tau_s=[u(1.5e-3, 4e-3), u(1.5e-3, 4e-3)], band_frac=[u(0.01, 0.05), u(0.01, 0.05)])
    if form == "stepper_servo2":
        return dict(step_frac=[u(0.005, 0.03), u(0.005, 0.03)], f_n_hz=[u(60, 150), u(60, 150)],
                    zeta=[u(0.1, 0.3), u(0.1, 0.3)])
    if form == "cogging_servo":
        return dict(tau_s=[u(1e-3, 4e-3), u(1e-3, 4e-3)], f_v_hz=u(300.0, 800.0),
                    gear=[u(50.0, 120.0), u(20.0, 50.0)], detents=[int(rng.choice([6, 12, 18])) for _ in range(2)],
                    a_cog_rad_s2=[u(2.0, 10.0), u(20.0, 100.0)], cog_phase=[u(0, 2 * math.pi) for _ in range(4)])
    if form == "gear_mesh_mode":
        return dict(tau_s=[u(1e-3, 4e-3), u(1e-3, 4e-3)], teeth=[int(rng.integers(40, 121)) for _ in range(2)],
                    te_rad=[u(1e-5, 1e-4), u(1e-5, 1e-4)], f_n_hz=[u(60, 200), u(60, 200)],
                    zeta=[u(0.02, 0.1), u(0.02, 0.1)], te_phase=[u(0, 2 * math.pi) for _ in range(4)])
    if form == "encoder_quantized_servo":
        return dict(tau_s=[u(2e-3, 5e-3), u(2e-3, 5e-3)], ti_per_tau=[u(5.0, 15.0), u(5.0, 15.0)],
                    quant_frac=[u(0.005, 0.02), u(0.005, 0.02)], f_v_hz=u(150.0, 400.0), servo_hz=u(1000.0, 4000.0),
                    enc_phase=[u(0.0, 1.0) for _ in range(4)])
    if form == "feedforward_servo":
        return dict(tau_s=[u(2e-3, 6e-3), u(2e-3, 6e-3)], k_ff=[u(0.8, 1.2), u(0.8, 1.2)], f_v_hz=u(150.0, 500.0))
    if form == "friction_comp_servo":
        return dict(tau_s=[u(1e-3, 4e-3), u(1e-3, 4e-3)], f_v_hz=u(300.0, 800.0),
                    a_f_rad_s2=[u(10.0, 30.0), u(100.0, 300.0)], k_comp=[u(0.5, 1.5), u(0.5, 1.5)])
    if form == "bar_coupled_modes":
        return dict(f_b_hz=u(18, 35), f_t_hz=u(18, 35), zeta_b=u(0.02, 0.08), zeta_t=u(0.02, 0.1),
                    e_m=u(0.002, 0.008), r_g_m=u(0.030, 0.040), s=u(0.05, 0.15))
    if form == "plate_rocking":
        return dict(f_r_hz=u(25, 60), zeta=u(0.02, 0.1), h_m=u(0.005, 0.015), r_y_m=u(0.025, 0.035))
    if form == "pid_torque_servo":
        return dict(f_c_hz=[u(20, 40), u(30, 60)], zeta=[u(0.6, 1.0), u(0.6, 1.0)], n_i=[u(3, 10), u(3, 10)],
                    n_f=[u(5, 10), u(5, 10)])
    if form == "two_mass_servo":
        return dict(tau_s=[u(3e-3, 6e-3), u(3e-3, 6e-3)], f_v_hz=[u(30, 80), u(60, 150)],
                    f_a_hz=[u(25, 50), u(50, 150)], inertia_ratio=[u(0.5, 3.0), u(0.5, 3.0)],
                    zeta_g=[u(0.02, 0.1), u(0.02, 0.1)])
    if form == "adhesion_dwell":
        return dict(force_n=u(0.3, 3.0) * TILE_WEIGHT_N, length_m=u(5e-5, 3e-4), tau_s=u(0.02, 0.2))
    if form == "kalman_tracker":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), tracking_index=u(0.4, 3.0))
    if form == "fibrous_sheet":
        return dict(anisotropy=u(0.35, 0.6) * float(rng.choice([-1.0, 1.0])))
    sgn = lambda: float(rng.choice([-1.0, 1.0]))
    if form == "notch_cascade_servo":
        return dict(f_n_hz=[u(20, 60), u(20, 60)], depth_db=[u(10, 25), u(10, 25)], zeta_n=[u(0.15, 0.4), u(0.15, 0.4)],
                    mode_over_fv=[u(1.5, 3.0), u(1.5, 3.0)], n_p=[u(3.0, 6.0), u(3.0, 6.0)])
    if form == "dob_servo":
        return dict(f_c_hz=[u(10, 25), u(10, 25)], zeta=[u(0.7, 1.0), u(0.7, 1.0)],
                    q_over_fc=[u(2.0, 4.0), u(2.0, 4.0)],
                    inertia_ratio=[math.exp(sgn() * u(math.log(1.25), math.log(2.0))) for _ in range(2)],
                    a_f_rad_s2=[u(2.0, 10.0), u(20.0, 100.0)])
    if form == "rate_dependent_adhesion":
        return dict(force_n=u(0.3, 3.0) * TILE_WEIGHT_N, length_m=u(5e-5, 3e-4), v0_m_s=u(0.01, 0.05),
                    exponent=u(0.3, 0.7))
    if form == "dahl_friction":
        return dict(presliding_m=u(2e-6, 2e-5))
    if form == "ema_smoother":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), alpha=u(0.3, 0.8), latency_s=u(0.0, 0.015))
    if form == "camera_scale_error":
        return dict(scale=1.0 + sgn() * u(0.03, 0.08), rotation_deg=sgn() * u(1.0, 4.0))
    if form == "warped_sheet":
        return dict(rest_angle_rad=sgn() * u(0.15, 0.3))
    if form == "delayed_digital_servo":
        hz = u(250.0, 1000.0)
        return dict(servo_hz=hz, servo_phase=u(0.0, 1.0), tau_s=[u(3.0, 8.0) / hz, u(3.0, 8.0) / hz])
    if form == "reference_smoothing_servo":
        return dict(window_s=[u(0.004, 0.016), u(0.004, 0.016)], tau_s=[u(1e-3, 3e-3), u(1e-3, 3e-3)])
    if form == "patchy_adhesion":
        r_c, a_c = 0.025 * math.sqrt(u(0.0, 1.0)), u(0, 2 * math.pi)
        return dict(force_n=u(0.5, 2.0) * TILE_WEIGHT_N, length_m=u(5e-5, 3e-4), radius_m=u(0.025, 0.040),
                    centre_m=[r_c * math.cos(a_c), r_c * math.sin(a_c)])
    if form == "slip_weakening_friction":
        return dict(weakening=u(0.4, 0.6), slip_m=u(1e-4, 5e-4), heal_s=u(0.2, 1.0))
    if form == "hardening_mount":
        return dict(f_0_hz=u(18, 30), zeta=u(0.05, 0.2), phi_h_rad=u(0.03, 0.08))
    if form == "butterworth_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), f_c_hz=u(8.0, 16.0), latency_s=u(0.0, 0.010))
    if form == "torn_sheet":
        return dict(n_torn=int(rng.integers(6, 11)), angle_rad=u(0, 2 * math.pi))
    if form == "velocity_filter_servo":
        return dict(f_v_hz=[u(60.0, 150.0), u(60.0, 150.0)], n_p=[u(3.0, 6.0), u(3.0, 6.0)],
                    r_f=[u(0.5, 2.0), u(0.5, 2.0)])
    if form == "pi_velocity_servo":
        return dict(f_v_hz=[u(60.0, 150.0), u(100.0, 200.0)], n_p=[u(3.0, 6.0), u(3.0, 6.0)],
                    n_n=[u(2.0, 6.0), u(2.0, 6.0)], f_c_hz=u(800.0, 1500.0))
    if form == "pressure_adhesion":
        return dict(force_n=u(0.5, 2.0) * TILE_WEIGHT_N, nsat_n=u(1.5, 4.0) * TILE_WEIGHT_N, length_m=u(5e-5, 3e-4))
    if form == "grain_friction":
        return dict(a=u(0.2, 0.4) * float(rng.choice([-1.0, 1.0])))
    if form == "bar_sway":
        return dict(f_s_hz=u(15, 20), zeta=u(0.02, 0.05), h_m=u(0.030, 0.045))
    if form == "resampled_pose":
        return dict(fps=float(rng.choice([30.0, 50.0, 60.0])), publish_hz=u(100.0, 200.0), latency_s=u(0.0, 0.010))
    if form == "viscous_sheet":
        return dict(c_b_scale=u(30.0, 60.0))
    if form == "plate_vibration":
        return dict(f_hz=float(rng.choice([25.0, 30.0, 50.0])), accel_m_s2=u(8.0, 15.0),
                    phase=u(0, 2 * math.pi))
    if form == "zv_shaper_servo":
        return dict(f_s_hz=[u(25.0, 50.0), u(25.0, 50.0)], zeta_s=[u(0.02, 0.1), u(0.02, 0.1)],
                    tau_s=[u(1e-3, 3e-3), u(1e-3, 3e-3)])
    if form == "delayed_feedback_servo":
        return dict(k_p=[u(30.0, 60.0), u(30.0, 60.0)], delay_s=u(0.002, 0.005), f_v_hz=[u(60.0, 150.0), u(60.0, 150.0)])
    if form == "cohesive_adhesion":
        return dict(force_n=u(0.5, 2.0) * TILE_WEIGHT_N, peak_m=u(5e-5, 1.5e-4), length_m=u(3e-4, 1e-3))
    if form == "wet_film_friction":
        return dict(c_n_s_per_m=u(2e-3, 1e-2))
    if form == "arm_axial_mode":
        return dict(f_a_hz=u(15.0, 30.0), zeta=u(0.02, 0.1))
    if form == "median_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), window=int(rng.choice([3, 5, 7])),
                    latency_s=u(0.0, 0.010))
    if form == "raised_plate":
        return dict(offset_m=u(0.008, 0.018))
    if form == "spongy_contact":
        return dict(contact_scale=u(0.1, 0.25))
    if form == "current_limited_servo":
        return dict(a_max_rad_s2=[u(25.0, 55.0), u(250.0, 550.0)], f_c_hz=[u(10.0, 25.0), u(10.0, 25.0)])
    if form == "back_emf_servo":
        return dict(a_stall_rad_s2=[u(35.0, 70.0), u(350.0, 700.0)], v0_rad_s=[u(0.8, 1.2), u(8.0, 12.0)],
                    f_c_hz=[u(10.0, 25.0), u(10.0, 25.0)])
    if form == "triboelectric_adhesion":
        return dict(force_n=u(0.2, 1.6) * TILE_WEIGHT_N, slip_m=u(0.005, 0.02), leak_s=u(2.0, 10.0),
                    length_m=u(0.003, 0.008))
    if form == "ratchet_friction":
        return dict(a=u(0.15, 0.35))
    if form == "table_rocking":
        return dict(f_t_hz=u(12.0, 20.0), zeta=u(0.02, 0.08), kappa_per_m=u(0.4, 1.2), h_m=u(0.3, 0.5),
                    l_m=u(0.9, 1.0))
    if form == "extrapolated_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), latency_s=u(0.010, 0.040))
    if form == "off_centre_sheet":
        return dict(across_m=u(0.003, 0.007) * float(rng.choice([-1.0, 1.0])), along_m=u(-0.003, 0.003))
    if form == "theta_zero_offset":
        return dict(offset_deg=u(1.0, 3.0) * float(rng.choice([-1.0, 1.0])))
    if form == "windup_servo":
        return dict(a_max_rad_s2=[u(30.0, 70.0), u(300.0, 700.0)], f_v_hz=[u(40.0, 80.0), u(60.0, 120.0)],
                    n_p=[u(3.0, 6.0), u(3.0, 6.0)], n_n=[u(3.0, 6.0), u(3.0, 6.0)])
    if form == "window_velocity_servo":
        return dict(f_v_hz=[u(60.0, 150.0), u(60.0, 150.0)], n_p=[u(3.0, 6.0), u(3.0, 6.0)],
                    r_w=[u(0.5, 1.5), u(0.5, 1.5)])
    if form == "stefan_adhesion":
        return dict(c_n_s_per_m=u(0.2, 1.0), film_m=u(2e-5, 5e-5), rupture_m=u(2e-4, 5e-4))
    if form == "rate_state_friction":
        return dict(a=u(0.01, 0.03), d_c_m=u(5e-6, 3e-5))
    if form == "wrist_pitch_modes":
        return dict(f_u_hz=u(25.0, 35.0), f_p_hz=u(30.0, 45.0), zeta_u=u(0.03, 0.1), zeta_p=u(0.03, 0.1),
                    mu=u(0.3, 0.6), d_m=u(0.005, 0.015), r_m=u(0.25, 0.35), l_m=u(0.5, 0.6))
    if form == "ghk_predictor":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), theta=u(0.3, 0.7), latency_s=u(0.010, 0.040))
    if form == "dished_plate":
        return dict(radius_m=u(1.0, 1.5) * float(rng.choice([-1.0, 1.0])))
    if form == "skinned_sheet":
        return dict(skin=u(0.3, 0.6) * float(rng.choice([-1.0, 1.0])))
    if form == "profiled_setpoint_servo":
        return dict(v_max_rad_s=[u(0.8, 2.0), u(9.0, 20.0)], a_max_rad_s2=[u(150.0, 400.0), u(2000.0, 5000.0)],
                    tau_s=[u(1.5e-3, 4e-3), u(1.5e-3, 4e-3)])
    if form == "valve_flow_servo":
        return dict(v_max_rad_s=[u(0.8, 2.0), u(9.0, 20.0)], tau_s=[u(2e-3, 5e-3), u(2e-3, 5e-3)],
                    delay_s=u(0.5e-3, 2e-3))
    if form == "clamped_cascade_servo":
        return dict(rate_hz=float(rng.choice([1000.0, 2000.0])), v_max_rad_s=[u(0.8, 2.0), u(9.0, 20.0)],
                    f_v_hz=[u(30.0, 60.0), u(30.0, 60.0)], n_p=[u(3.0, 6.0), u(3.0, 6.0)],
                    n_n=[u(4.0, 8.0), u(4.0, 8.0)])
    if form == "yield_bridge_adhesion":
        return dict(force_n=u(0.5, 2.0) * TILE_WEIGHT_N, make_n=u(1.5, 3.0) * TILE_WEIGHT_N / 4,
                    length_m=u(1e-4, 4e-4))
    if form == "elliptic_friction":
        return dict(a=u(0.15, 0.35), axis_rad=u(20.0, 70.0) * math.pi / 180 * float(rng.choice([-1.0, 1.0])))
    if form == "jenkins_mount":
        return dict(f_0_hz=u(30.0, 45.0), r=u(0.3, 0.55), phi_y_rad=u(0.004, 0.015), zeta=u(0.01, 0.03))
    if form == "held_pose_dropouts":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), loss=u(0.1, 0.3), burst=u(1.5, 4.0),
                    latency_s=u(0.0, 0.010))
    if form == "slotted_plate":
        return dict(width_m=u(3e-3, 5e-3), pitch_m=u(12e-3, 20e-3), offset_m=u(0.0, 1.0))
    if form == "oval_sheet":
        return dict(aspect=u(0.65, 0.85), angle_rad=u(0.0, math.pi))
    if form == "mesh_friction_servo":
        return dict(c=[u(0.15, 0.35), u(0.15, 0.35)], f_c_hz=[u(10.0, 20.0), u(10.0, 20.0)])
    if form == "speed_scaled_servo":
        return dict(v_lim_rad_s=[u(1.5, 3.0), u(7.0, 10.0)], t_s=u(4e-3, 16e-3), tau_s=u(1.5e-3, 3e-3))
    if form == "slip_clutch_servo":
        return dict(a_slip_rad_s2=[u(35.0, 60.0), u(350.0, 600.0)], tau_s=[u(1.5e-3, 3e-3), u(1.5e-3, 3e-3)])
    if form == "wiped_film_adhesion":
        return dict(force_n=u(0.5, 2.0) * TILE_WEIGHT_N, wipe_m=u(1e-3, 5e-3), rewet_s=u(0.02, 0.1),
                    length_m=u(5e-5, 3e-4))
    if form == "area_lag_friction":
        return dict(tau_s=u(10e-3, 50e-3), share=u(0.2, 0.4))
    if form == "keyed_hub_play":
        return dict(f_0_hz=u(30.0, 50.0), zeta=u(0.02, 0.05), gap_rad=u(0.0015, 0.005))
    if form == "stale_transform_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), lead_s=u(5e-3, 25e-3))
    if form == "ring_sheet":
        return dict(hole=u(0.3, 0.5))
    if form == "backlash_link_servo":
        return dict(joint=int(rng.integers(0, 2)), tau_s=[u(1.5e-3, 3e-3), u(1.5e-3, 3e-3)], gap_rad=u(5e-4, 1.5e-3),
                    f_g_hz=u(30.0, 50.0), zeta=u(0.05, 0.15))
    if form == "dragging_brake_servo":
        return dict(joint=int(rng.integers(0, 2)), f_v_hz=[u(60.0, 120.0), u(80.0, 150.0)],
                    n_p=[u(3.0, 5.0), u(3.0, 5.0)], n_n=[u(4.0, 6.0), u(4.0, 6.0)], a_s_rad_s2=u(40.0, 100.0),
                    kinetic=u(0.5, 0.8), v_s_rad_s=u(0.005, 0.02))
    if form == "host_stall_servo":
        return dict(host_hz=float(rng.choice([500.0, 1000.0])), host_phase=u(0.0, 1.0), k_p=u(40.0, 60.0),
                    f_v_hz=[u(100.0, 200.0), u(100.0, 200.0)], stall_rate_hz=u(1.0, 4.0), stall_s=u(3e-3, 8e-3),
                    seed=int(rng.integers(0, 2 ** 31)))
    if form == "wetting_adhesion":
        return dict(force_n=u(0.5, 2.0) * TILE_WEIGHT_N, uptake_s=u(0.2, 1.0), dry_s=u(3.0, 10.0),
                    length_m=u(5e-5, 3e-4))
    if form == "nap_friction":
        return dict(a=u(0.04, 0.1), angle_rad=u(0.0, 2 * math.pi))
    if form == "zener_bushing":
        return dict(f_0_hz=u(22.0, 30.0), stiffening=u(1.3, 1.7), tau_s=u(2e-3, 8e-3))
    if form == "interpolated_tf_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), tf_hz=u(30.0, 60.0), tf_phase=u(0.0, 1.0))
    if form == "lopsided_sheet":
        return dict(gradient=u(0.15, 0.35), angle_rad=u(0.0, 2 * math.pi))
    if form == "cubic_interpolated_servo":
        return dict(update_hz=u(100.0, 250.0), hold_phase=u(0.0, 1.0), tau_s=[u(1e-3, 3e-3), u(1e-3, 3e-3)])
    if form == "dead_time_servo":
        share = u(0.03, 0.06)      # the dead time over the PWM period, t_d f_pwm
        return dict(dead_share=share, a_dead_rad_s2=[share * 600.0, share * 6000.0],
                    f_v_hz=[u(60.0, 120.0), u(80.0, 150.0)], n_p=[u(3.0, 5.0), u(3.0, 5.0)],
                    n_n=[u(4.0, 6.0), u(4.0, 6.0)])
    if form == "inertia_mismatch_servo":
        sign = float(rng.choice([-1.0, 1.0]))    # the inertia set too low or too high, alike on every joint
        return dict(ratio=[1.0 + sign * u(0.2, 0.4), 1.0 + sign * u(0.2, 0.4)], f_c_hz=[u(10.0, 20.0), u(10.0, 20.0)])
    if form == "pendular_bridge_adhesion":
        # the bridge's volume V on an asperity of radius R: s_v = sqrt(V / (pi R)), rupture at (1 + theta / 2) V^(1/3)
        r_a, s_v, theta = u(1e-3, 3e-3), u(2e-5, 5e-5), u(0.0, 1.0)
        vol = math.pi * r_a * s_v * s_v
        return dict(force_n=u(0.3, 1.0) * TILE_WEIGHT_N, volume_m=s_v, asperity_m=r_a, contact_angle_rad=theta,
                    length_m=(1.0 + theta / 2.0) * vol ** (1.0 / 3.0))
    if form == "ploughing_friction":
        return dict(a=u(0.1, 0.3))
    if form == "grommet_mount":
        return dict(f_0_hz=u(25.0, 40.0), eta=u(0.1, 0.4))
    if form == "lens_distortion_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), k1=-u(0.2, 0.4), height_m=u(0.1, 0.15),
                    centre_m=u(0.01, 0.025), centre_angle_rad=u(0.0, 2 * math.pi))
    if form == "floured_plate":
        return dict(factor=u(0.4, 0.7), radius_m=u(0.02, 0.035), centre_m=u(0.0, 0.02),
                    centre_angle_rad=u(0.0, 2 * math.pi))
    if form == "regen_bus_servo":
        # joint 4's drive without a braking resistor: its bus capacitor's headroom above the supply over the joint's
        # inertia (load and rotor), and the winding's braking rate b = 1 / tau_m (k_t^2 / (R J))
        cap, v_max = u(100e-6, 220e-6), u(27.0, 28.0)
        return dict(f_c_hz=[u(10.0, 20.0), u(10.0, 20.0)], bus_f=cap, v_max=v_max,
                    e_max_rad2_s2=0.5 * cap * (v_max ** 2 - REGEN_BUS_V ** 2) / REGEN_INERTIA_KG_M2,
                    b_per_s=u(100.0, 200.0))
    if form == "gear_ratio_servo":
        return dict(scale=1.0 + sgn() * u(0.01, 0.04))
    if form == "bell_bond_adhesion":
        return dict(force_n=u(0.5, 2.0) * TILE_WEIGHT_N, stretch_m=u(5e-5, 1.5e-4), beta_m=u(1.5e-5, 4e-5),
                    k0_per_s=u(1.0, 10.0), kon_per_s=u(50.0, 200.0))
    if form == "derjaguin_friction":
        return dict(share=u(0.2, 0.8))
    if form == "seal_drag_torsion":
        return dict(f_c_hz=u(30.0, 50.0), zeta=u(0.02, 0.05), a_f_rad_s2=u(50.0, 200.0))
    if form == "specular_glare_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), height_m=u(0.18, 0.3),
                    offset_m=[u(-0.02, 0.02), u(-0.02, 0.02)], lobe_deg=u(1.0, 3.0))
    if form == "plane_parallax_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), height_m=u(0.18, 0.35), offset_m=u(0.0, 0.15),
                    offset_angle_rad=u(0.0, 2 * math.pi), assumed_m=u(0.0, 2e-3))
    if form == "cracked_sheet":
        return dict(length=u(0.3, 0.8), angle_rad=u(0.0, 2 * math.pi), offset_m=u(-0.005, 0.005))
    if form == "independent_joint_servo":
        # the arm's geometry (config/arm.yaml's defaults) and its masses; joint 3 passive, joint 4 exact
        arm = ArmConfig()
        l1, l2, x0 = arm.link1_m, arm.link2_m, arm.wrist_x0_m
        q20 = -math.acos((x0 * x0 - l1 * l1 - l2 * l2) / (2 * l1 * l2))   # elbow-up: q2 < 0
        return dict(l1_m=l1, l2_m=l2, q2_0_rad=q20, m_link_kg=[u(0.3, 0.8), u(0.3, 0.8)], m_elbow_kg=u(0.3, 0.8),
                    m_wrist_kg=u(0.8, 2.0), rotor_kg_m2=[u(0.02, 0.12), u(0.02, 0.12)], f_c_hz=u(15.0, 30.0))
    if form == "gain_switching_servo":
        return dict(f_v_hz=[u(60.0, 120.0), u(80.0, 150.0)], n_p=[u(3.0, 5.0), u(3.0, 5.0)],
                    low_ratio=[u(0.2, 0.5), u(0.2, 0.5)], v_th_rad_s=[u(0.05, 0.3), u(1.0, 4.0)],
                    switch_s=u(2e-3, 10e-3))
    if form == "edge_meniscus_adhesion":
        # the capillary line force gamma (1 + cos theta) along a 10 mm tile edge, the meniscus' height on the edge
        gamma, theta = u(0.04, 0.07), math.radians(u(30.0, 70.0))
        cap = math.sqrt(gamma / (1000.0 * 9.81))
        return dict(gamma_n_m=gamma, contact_angle_rad=theta, force_n=gamma * (1.0 + math.cos(theta)) * 0.01,
                    length_m=cap * math.sqrt(2.0 * (1.0 - math.sin(theta))))
    if form == "slack_belt_torsion":
        return dict(f_0_hz=u(30.0, 50.0), zeta=u(0.04, 0.1), phi_s_rad=u(0.002, 0.015))
    if form == "offset_tag_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), offset_m=u(0.002, 0.008),
                    offset_angle_rad=u(0.0, 2 * math.pi), tag_m=u(0.015, 0.02), turn_deg=sgn() * u(1.0, 5.0))
    if form == "coarse_clock_pose":
        return dict(fps=float(rng.choice([50.0, 60.0])), tick_s=float(rng.choice(CLOCK_TICKS_S)),
                    tick_phase=u(0.0, 1.0), latency_s=u(0.0, 0.010))
    if form == "hysteresis_friction":
        return dict(rise=u(0.1, 0.3), v_peak_m_s=u(0.01, 0.1), width_dec=u(0.6, 1.0))
    if form == "crusted_sheet":
        return dict(crust=u(0.5, 1.5))
    if form == "feedforward_filter_servo":
        return dict(f_c_hz=[u(10.0, 20.0), u(10.0, 20.0)], t_v_s=[u(0.5e-3, 2e-3), u(0.5e-3, 2e-3)],
                    t_a_s=[u(1e-3, 4e-3), u(1e-3, 4e-3)])
    if form == "viscous_gear_servo":
        return dict(f_c_hz=[u(10.0, 20.0), u(10.0, 20.0)], b_per_s=[u(8.0, 25.0), u(4.0, 12.0)])
    if form == "pinned_bridge_adhesion":
        # the bridge's pull with its contact line receding (the strongest), the advancing one's share of it
        th_a, th_r = u(60.0, 85.0), u(10.0, 40.0)
        return dict(force_n=u(0.4, 1.2) * TILE_WEIGHT_N, advancing_deg=th_a, receding_deg=th_r,
                    advancing=math.cos(math.radians(th_a)) / math.cos(math.radians(th_r)), pin_m=u(1e-5, 4e-5),
                    length_m=u(1e-4, 4e-4))
    if form == "hersey_friction":
        return dict(share=u(0.3, 0.6), v_t_m_s=u(0.01, 0.06))
    if form == "hub_end_float":
        e = u(0.3, 0.7)      # the stop's coefficient of restitution, a linear contact's damping from it
        return dict(gap_m=u(1e-4, 3e-4), mu_bore=u(0.1, 0.3), f_s_hz=u(300.0, 800.0), restitution=e,
                    zeta=-math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2))
    if form == "frame_counter_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), rate_error=sgn() * u(0.003, 0.015),
                    latency_s=u(0.005, 0.020))
    if form == "detect_track_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), detect_hz=u(5.0, 15.0), detect_phase=u(0.0, 1.0),
                    flow_gain=u(0.9, 0.98))
    if form == "plastic_sheet":
        return dict(yield_rad=u(0.08, 0.2))
    if form == "chord_waypoint_servo":
        return dict(waypoint_hz=u(40.0, 100.0), waypoint_phase=u(0.0, 1.0), tau_s=[u(1e-3, 3e-3), u(1e-3, 3e-3)])
    if form == "dual_loop_servo":
        return dict(f_a_hz=[u(25.0, 50.0), u(50.0, 150.0)], f_v_ratio=[u(0.5, 1.0), u(0.5, 1.0)],
                    n_p=[u(4.0, 8.0), u(4.0, 8.0)], inertia_ratio=[u(0.5, 3.0), u(0.5, 3.0)],
                    zeta_g=[u(0.02, 0.1), u(0.02, 0.1)])
    if form in ("smear_patch_adhesion", "oily_patch_friction"):
        r_c, a_c = u(0.0, 0.015), u(0.0, 2 * math.pi)     # the patch's centre on the sheet (sheet frame)
        d = dict(radius_m=u(0.012, 0.022), centre_m=[r_c * math.cos(a_c), r_c * math.sin(a_c)])
        if form == "smear_patch_adhesion":
            return dict(d, force_n=u(0.5, 2.0) * TILE_WEIGHT_N, length_m=u(5e-5, 3e-4))
        return dict(d, factor=u(0.4, 0.7))
    if form == "coupling_torsion_chain":
        return dict(f_c_hz=u(28.0, 45.0), f_b_hz=u(60.0, 100.0), inertia_ratio=u(0.3, 1.0), zeta_c=u(0.05, 0.15),
                    zeta_b=u(0.01, 0.04))
    if form == "camera_mount_sway":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), f_m_hz=u(18.0, 30.0), zeta=u(0.01, 0.05),
                    kappa=u(0.1, 0.25))
    if form == "oblique_view_pose":
        return dict(fps=float(rng.choice([60.0, 90.0, 120.0])), tilt_deg=u(10.0, 25.0), azimuth_rad=u(0.0, 2 * math.pi))
    if form == "topped_sheet":
        r_c, a_c = u(0.0, 0.01), u(0.0, 2 * math.pi)
        return dict(mass_kg=u(1e-3, 3e-3), radius_m=u(0.012, 0.018),
                    centre_m=[r_c * math.cos(a_c), r_c * math.sin(a_c)])
    raise ValueError(f"unknown reality form {form!r}")


# ---- actuation ------------------------------------------------------------------------------------------

def servo2_H(omega: float, f_n_hz: float, zeta: float) -> complex:
    """Frequency response of the second-order servo at omega (rad/s)."""
    wn = 2 * math.pi * f_n_hz
    return wn * wn / (wn * wn - omega * omega + 2j * zeta * wn * omega)


def lag3_H(omega: float, tau_s: float) -> complex:
    return 1.0 / (1.0 + 1j * omega * tau_s) ** 3


def cascade_H(omega: float, tau_s: float, f_v_hz: float) -> complex:
    """A position loop (v_ref = e / tau) around a velocity loop of bandwidth f_v: the linear part of the cogging
    servo, (w_v / tau) / (s^2 + w_v s + w_v / tau); 1 / (1 + s tau) as w_v tau grows."""
    wv, s = 2 * math.pi * f_v_hz, 1j * omega
    return (wv / tau_s) / (s * s + wv * s + wv / tau_s)


def pi_cascade_H(omega: float, tau_s: float, ti_s: float, f_v_hz: float) -> complex:
    """The same with a PI position loop (v_ref = (e + int e / T_i) / tau), continuous: the linear part of the
    quantised-encoder servo."""
    wv, s = 2 * math.pi * f_v_hz, 1j * omega
    k = wv / tau_s
    return k * (s + 1 / ti_s) / (s ** 3 + wv * s * s + k * s + k / ti_s)


def feedforward_H(omega: float, tau_s: float, k_ff: float, f_v_hz: float) -> complex:
    """A position loop with velocity feed-forward (v_ref = k_ff x' + e / tau) around a velocity loop of bandwidth
    f_v: w_v (k_ff s + 1 / tau) / (s^2 + w_v s + w_v / tau)."""
    wv, s = 2 * math.pi * f_v_hz, 1j * omega
    return wv * (k_ff * s + 1 / tau_s) / (s * s + wv * s + wv / tau_s)


def _lfilter_ct(num, den, x: np.ndarray, dt: float) -> np.ndarray:
    """Continuous transfer function num/den applied to x (sampled at dt, at rest before x[0]), bilinear."""
    b, a = signal.bilinear(num, den, fs=1.0 / dt)
    return signal.lfilter(b, a, x)


def _sos_ct(num, den, x: np.ndarray, dt: float) -> np.ndarray:
    """As _lfilter_ct, in second-order sections (a higher-order filter with its poles near z = 1 keeps its
    precision)."""
    z, p, k = signal.bilinear_zpk(*signal.tf2zpk(num, den), fs=1.0 / dt)
    return signal.sosfilt(signal.zpk2sos(z, p, k), x)


def _mode2(x: np.ndarray, f_n_hz: float, zeta: float, dt: float) -> np.ndarray:
    """x through w_n^2 / (s^2 + 2 zeta w_n s + w_n^2) (servo2_H in the time domain)."""
    wn = 2 * math.pi * f_n_hz
    return _lfilter_ct([wn * wn], [1.0, 2 * zeta * wn, wn * wn], x, dt)


@nb.njit(cache=True)
def _play(x, width):
    """Backlash (play) of total width: the output stays until the input pushes it from one side."""
    y = np.zeros_like(x)
    h = 0.5 * width
    for i in range(1, len(x)):
        y[i] = min(max(y[i - 1], x[i] - h), x[i] + h)
    return y


@nb.njit(cache=True)
def _slew(x, dt, tau, vmax):
    y = np.zeros_like(x)
    for i in range(1, len(x)):
        # midpoint step of y' = clip((x - y) / tau, -vmax, vmax)
        r = (x[i - 1] - y[i - 1]) / tau
        r = min(max(r, -vmax), vmax)
        ym = y[i - 1] + 0.5 * dt * r
        r = (0.5 * (x[i - 1] + x[i]) - ym) / tau
        r = min(max(r, -vmax), vmax)
        y[i] = y[i - 1] + dt * r
    return y


@nb.njit(cache=True)
def _deadband(x, dt, tau, band):
    """q' = (e - band sgn e) / tau outside the band, 0 inside it (e = x - q), midpoint steps from rest."""
    y = np.zeros_like(x)
    for i in range(1, len(x)):
        e = x[i - 1] - y[i - 1]
        r = 0.0 if abs(e) <= band else (e - band * math.copysign(1.0, e)) / tau
        ym = y[i - 1] + 0.5 * dt * r
        e = 0.5 * (x[i - 1] + x[i]) - ym
        r = 0.0 if abs(e) <= band else (e - band * math.copysign(1.0, e)) / tau
        y[i] = y[i - 1] + dt * r
    return y


@nb.njit(cache=True)
def _cogging(x, dt, tau, wv, a_cog, k, phase):
    """q'' = w_v ((x - q) / tau - q') + a_cog sin(k q + phase) (a position-periodic torque per unit inertia)
    from the loop's rest equilibrium under the cogging, midpoint steps; returned from that rest pose."""
    q0 = 0.0
    for _ in range(100):  # rest: (w_v / tau) q0 = a_cog sin(k q0 + phase), a contraction (k a_cog tau / w_v < 1)
        q0 = tau / wv * a_cog * math.sin(k * q0 + phase)
    y = np.zeros_like(x)
    q, v = q0, 0.0
    for i in range(1, len(x)):
        acc = wv * ((x[i - 1] - q) / tau - v) + a_cog * math.sin(k * q + phase)
        qm, vm = q + 0.5 * dt * v, v + 0.5 * dt * acc
        acc = wv * ((0.5 * (x[i - 1] + x[i]) - qm) / tau - vm) + a_cog * math.sin(k * qm + phase)
        q, v = q + dt * vm, v + dt * acc
        y[i] = q - q0
    return y


@nb.njit(cache=True)
def _quantized_pi(x, dt, tau, ti, wv, quantum, phase, ts):
    """A digital PI position loop every ts on an encoder of the given quantum (reading the centre of the count;
    counts change at q = (n - phase) quantum), its velocity reference held to the next sample and followed by a
    first-order velocity loop w_v (exact between steps). From rest at the nominal pose."""
    y = np.zeros_like(x)
    q, v, integ, vref, t_next = 0.0, 0.0, 0.0, 0.0, 0.0
    a = math.exp(-wv * dt)
    for i in range(1, len(x)):
        if (i - 1) * dt >= t_next - 1e-9 * dt:
            m = quantum * (math.floor(q / quantum + phase) + 0.5 - phase) if quantum > 0 else q
            e = x[i - 1] - m
            integ += e * ts
            vref = (e + integ / ti) / tau
            t_next += ts
        q += vref * dt + (v - vref) * (1.0 - a) / wv
        v = vref + (v - vref) * a
        y[i] = q
    return y


@nb.njit(cache=True)
def _friction_servo(x, dt, tau, wv, a_f, a_comp):
    """q'' = w_v ((x - q) / tau - q') + a_comp sgn(x') - a_f sgn(q'), sticking at q' = 0 while
    |w_v (x - q) / tau + a_comp sgn(x')| <= a_f; each step exact for the velocity loop with its reference and the
    torques held at the midpoint (reference from the midpoint predictor of q), a reversal ending the step's motion
    where q' reaches 0. From rest at the nominal pose."""
    y = np.zeros_like(x)
    q, v = 0.0, 0.0
    a = math.exp(-wv * dt)
    for i in range(1, len(x)):
        dx = x[i] - x[i - 1]
        comp = a_comp * (1.0 if dx > 0 else (-1.0 if dx < 0 else 0.0))
        vref = (0.5 * (x[i - 1] + x[i]) - (q + 0.5 * dt * v)) / tau
        if v == 0.0:
            drive = wv * vref + comp
            if abs(drive) <= a_f:
                y[i] = q
                continue
            sg = 1.0 if drive > 0 else -1.0
        else:
            sg = 1.0 if v > 0 else -1.0
        vinf = vref + (comp - a_f * sg) / wv
        vn = vinf + (v - vinf) * a
        if v != 0.0 and vn * sg < 0.0:   # q' reaches 0 within the step: stop there
            t0 = -math.log(vinf / (vinf - v)) / wv
            q += vinf * t0 + (v - vinf) * (1.0 - math.exp(-wv * t0)) / wv
            v = 0.0
        else:
            q += vinf * dt + (v - vinf) * (1.0 - a) / wv
            v = vn
        y[i] = q
    return y


@nb.njit(cache=True)
def _pid_torque(x, dt, kp, ki, kd, tf):
    """q'' = k_p e + k_i int e + k_d d, T_f d' + d = e' (e = x - q), as states q, q', int e and z (the error
    low-passed, d = (e - z) / T_f); midpoint steps (x linear between samples) from rest."""
    y = np.zeros_like(x)
    q, v, ie, z = 0.0, 0.0, 0.0, 0.0
    for i in range(1, len(x)):
        e = x[i - 1] - q
        d = (e - z) / tf
        acc = kp * e + ki * ie + kd * d
        qm, vm, iem, zm = q + 0.5 * dt * v, v + 0.5 * dt * acc, ie + 0.5 * dt * e, z + 0.5 * dt * d
        e = 0.5 * (x[i - 1] + x[i]) - qm
        d = (e - zm) / tf
        acc = kp * e + ki * iem + kd * d
        q, v, ie, z = q + dt * vm, v + dt * acc, ie + dt * e, z + dt * d
        y[i] = q
    return y


@nb.njit(cache=True)
def _two_mass(x, dt, tau, wv, r, wa, zg):
    """Motor (q_m) and load (q_l) joined by the gear's spring and damper, the cascade closed on the motor:
    q_m'' = (1 + r) w_v ((x - q_m) / tau - q_m') - r g, q_l'' = g, g = w_a^2 (q_m - q_l) + 2 zeta_g w_a (q_m' - q_l');
    midpoint steps (x linear between samples) from rest. Returns the load."""
    y = np.zeros_like(x)
    qm, vm, ql, vl = 0.0, 0.0, 0.0, 0.0
    for i in range(1, len(x)):
        g = wa * wa * (qm - ql) + 2.0 * zg * wa * (vm - vl)
        am = (1.0 + r) * wv * ((x[i - 1] - qm) / tau - vm) - r * g
        qm2, vm2, ql2, vl2 = qm + 0.5 * dt * vm, vm + 0.5 * dt * am, ql + 0.5 * dt * vl, vl + 0.5 * dt * g
        g2 = wa * wa * (qm2 - ql2) + 2.0 * zg * wa * (vm2 - vl2)
        am2 = (1.0 + r) * wv * ((0.5 * (x[i - 1] + x[i]) - qm2) / tau - vm2) - r * g2
        qm, vm, ql, vl = qm + dt * vm2, vm + dt * am2, ql + dt * vl2, vl + dt * g2
        y[i] = ql
    return y


def velocity_filter_tf(p: dict, g: int) -> tuple[list, list]:
    """velocity_filter_servo's group g: v_ref = (x - q) / tau, q'' = w_v (v_ref - v_f), the velocity estimate v_f =
    q' / (1 + s T_f): H = (w_v / tau) (1 + s T_f) / (T_f s^3 + s^2 + w_v (1 + T_f / tau) s + w_v / tau), tau = n_p / w_v,
    T_f = r_f / w_v (numerator, denominator, highest power first)."""
    wv = 2 * math.pi * p["f_v_hz"][g]
    tau, tf = p["n_p"][g] / wv, p["r_f"][g] / wv
    return [wv / tau * tf, wv / tau], [tf, 1.0, wv * (1.0 + tf / tau), wv / tau]


def pi_velocity_tf(p: dict, g: int) -> tuple[list, list]:
    """pi_velocity_servo's group g: v_ref = K_p (x - q), the current (torque / J) reference K_v (1 + 1 / (s T_n))
    (v_ref - q'), the current loop 1 / (1 + s T_c), q'' = the current: H = K_v K_p (1 + s T_n) / (T_n T_c s^4 + T_n s^3
    + K_v T_n s^2 + K_v (1 + K_p T_n) s + K_v K_p), K_v = w_v, K_p = w_v / n_p, T_n = n_n / w_v, T_c = 1 / w_c."""
    wv = 2 * math.pi * p["f_v_hz"][g]
    kp, tn, tc = wv / p["n_p"][g], p["n_n"][g] / wv, 1.0 / (2 * math.pi * p["f_c_hz"])
    return [wv * kp * tn, wv * kp], [tn * tc, tn, wv * tn, wv * (1.0 + kp * tn), wv * kp]


def tf_H(tf: tuple[list, list], omega: float) -> complex:
    """A (numerator, denominator) transfer function at omega (rad/s)."""
    s = 1j * omega
    return complex(np.polyval(tf[0], s) / np.polyval(tf[1], s))


def notch_H(omega: float, f_n_hz: float, depth_db: float, zeta_n: float) -> complex:
    """The notch (s^2 + 2 zeta_z w_n s + w_n^2) / (s^2 + 2 zeta_n w_n s + w_n^2), zeta_z = zeta_n 10^(-depth / 20)
    (its gain at w_n), at omega (rad/s)."""
    wn, s = 2 * math.pi * f_n_hz, 1j * omega
    zz = zeta_n * 10 ** (-depth_db / 20)
    return (s * s + 2 * zz * wn * s + wn * wn) / (s * s + 2 * zeta_n * wn * s + wn * wn)


def notch_gains(p: dict, g: int) -> tuple[float, float, float, float, float]:
    """w_v, tau, w_n, zeta_z, zeta_n of notch_cascade_servo's group g (0: joints 1-3, 1: joint 4)."""
    fn = p["f_n_hz"][g]
    wv = 2 * math.pi * fn / p["mode_over_fv"][g]
    zn = p["zeta_n"][g]
    return wv, p["n_p"][g] / wv, 2 * math.pi * fn, zn * 10 ** (-p["depth_db"][g] / 20), zn


@nb.njit(cache=True)
def _notch_cascade(x, xd, xdd, dt, wv, tau, wn, zz, zn):
    """q'' = N(s) u, u = x'' + w_v (x' - q') + (w_v / tau) (x - q) (the torque reference per unit inertia: the
    trajectory's acceleration and velocity fed forward, the cascade's feedback), N the notch as the state z'' +
    2 zeta_n w_n z' + w_n^2 z = u, N u = u + 2 (zeta_z - zeta_n) w_n z'; RK4 steps (inputs linear between samples)
    from rest."""
    y = np.zeros_like(x)
    st = np.zeros(4)
    k = np.zeros((4, 4))
    for i in range(1, len(x)):
        for c in range(4):
            a = 0.0 if c == 0 else (0.5 if c < 3 else 1.0)
            X = x[i - 1] + a * (x[i] - x[i - 1])
            Xd = xd[i - 1] + a * (xd[i] - xd[i - 1])
            Xdd = xdd[i - 1] + a * (xdd[i] - xdd[i - 1])
            h = 0.0 if c == 0 else (0.5 * dt if c < 3 else dt)
            q = st[0] + h * k[c - 1, 0] if c else st[0]
            v = st[1] + h * k[c - 1, 1] if c else st[1]
            z = st[2] + h * k[c - 1, 2] if c else st[2]
            zd = st[3] + h * k[c - 1, 3] if c else st[3]
            u = Xdd + wv * (Xd - v) + wv / tau * (X - q)
            k[c, 0] = v
            k[c, 1] = u + 2.0 * (zz - zn) * wn * zd
            k[c, 2] = zd
            k[c, 3] = u - 2.0 * zn * wn * zd - wn * wn * z
        for r in range(4):
            st[r] += dt / 6.0 * (k[0, r] + 2.0 * k[1, r] + 2.0 * k[2, r] + k[3, r])
        y[i] = st[0]
    return y


def dob_gains(p: dict, g: int) -> tuple[float, float, float, float, float]:
    """k_p, k_d, w_q, rho (nominal over true inertia), a_f of dob_servo's group g."""
    wc = 2 * math.pi * p["f_c_hz"][g]
    return wc * wc, 2 * p["zeta"][g] * wc, wc * p["q_over_fc"][g], p["inertia_ratio"][g], p["a_f_rad_s2"][g]


DOB_FRICTION_V_S = 0.02   # rad/s: the joint's Coulomb friction a_f tanh(q' / v_s) (its pre-sliding, smoothed)


@nb.njit(cache=True)
def _dob(x, xd, xdd, dt, kp, kd, wq, rho, a_f, v_s):
    """A position loop with a disturbance observer, per unit of the drive's nominal inertia J_n: a_ref = x'' +
    k_d (x' - q') + k_p (x - q), u = a_ref + d^ (the torque command / J_n), the joint q'' = rho u - a_f tanh(q' / v_s)
    (rho = J_n / J), the observer d^ = Q u - Q s^2 q, Q = w_q^2 / (s + w_q)^2, as the states r (Q u: r'' + 2 w_q r' +
    w_q^2 r = w_q^2 u) and p (p'' + 2 w_q p' + w_q^2 p = q: Q s^2 q = w_q^2 (q - 2 w_q p' - w_q^2 p)); RK4 steps
    (inputs linear between samples) from rest."""
    y = np.zeros_like(x)
    st = np.zeros(6)
    k = np.zeros((4, 6))
    cur = np.zeros(6)
    for i in range(1, len(x)):
        for c in range(4):
            a = 0.0 if c == 0 else (0.5 if c < 3 else 1.0)
            h = 0.0 if c == 0 else (0.5 * dt if c < 3 else dt)
            for r in range(6):
                cur[r] = st[r] + h * k[c - 1, r] if c else st[r]
            q, v, rq, rqd, pq, pqd = cur[0], cur[1], cur[2], cur[3], cur[4], cur[5]
            X = x[i - 1] + a * (x[i] - x[i - 1])
            Xd = xd[i - 1] + a * (xd[i] - xd[i - 1])
            Xdd = xdd[i - 1] + a * (xdd[i] - xdd[i - 1])
            dhat = rq - wq * wq * (q - 2.0 * wq * pqd - wq * wq * pq)
            u = Xdd + kd * (Xd - v) + kp * (X - q) + dhat
            k[c, 0] = v
            k[c, 1] = rho * u - a_f * math.tanh(v / v_s)
            k[c, 2] = rqd
            k[c, 3] = wq * wq * (u - rq) - 2.0 * wq * rqd
            k[c, 4] = pqd
            k[c, 5] = q - 2.0 * wq * pqd - wq * wq * pq
        for r in range(6):
            st[r] += dt / 6.0 * (k[0, r] + 2.0 * k[1, r] + 2.0 * k[2, r] + k[3, r])
        y[i] = st[0]
    return y


@nb.njit(cache=True)
def _delayed_digital_loop(xs, k_gain):
    """A digital position loop whose output goes out one period late: the joint's speed over period k is
    (x_k-1 - q_k-1) / tau (computed at k - 1, written at k), so q_k+1 = q_k + K (x_k-1 - q_k-1), K = T / tau.
    xs: the command at the sample instants; returns q at them (from rest)."""
    q = np.zeros_like(xs)
    for k in range(1, len(xs) - 1):
        q[k + 1] = q[k] + k_gain * (xs[k - 1] - q[k - 1])
    return q


def delayed_loop_H(omega: float, servo_hz: float, tau_s: float) -> complex:
    """The loop's response at the sample instants, K z^-2 / (1 - z^-1 + K z^-2), z = e^(i w T)."""
    z = np.exp(1j * omega / servo_hz)
    k = 1.0 / (servo_hz * tau_s)
    return complex(k / z ** 2 / (1 - 1 / z + k / z ** 2))


def moving_average(x: np.ndarray, dt: float, window_s: float) -> np.ndarray:
    """The drive's position-reference moving average over the last window_s (x at rest, 0, before x[0]); a
    fractional last sample keeps the window exact: H = (1 - e^(-s T)) / (s T)."""
    n = window_s / dt
    k = int(math.floor(n))
    w = np.full(k + 1, 1.0)
    w[k] = n - k
    return np.convolve(x, w / n)[:len(x)]


def zv_shaper(f_s_hz: float, zeta_s: float) -> tuple[float, float, float]:
    """The zero-vibration input shaper tuned to a mode (f_s, zeta_s): impulses A1 at 0 and A2 at T_d, half the mode's
    damped period: A1 = 1 / (1 + K), A2 = K / (1 + K), K = exp(-zeta pi / sqrt(1 - zeta^2))."""
    r = math.sqrt(1.0 - zeta_s * zeta_s)
    k = math.exp(-zeta_s * math.pi / r)
    return 1.0 / (1.0 + k), k / (1.0 + k), 0.5 / (f_s_hz * r)


def zv_shaper_H(omega: float, f_s_hz: float, zeta_s: float, tau_s: float) -> complex:
    """zv_shaper_servo: (A1 + A2 e^(-s T_d)) / (1 + s tau) at omega (rad/s)."""
    a1, a2, td = zv_shaper(f_s_hz, zeta_s)
    return (a1 + a2 * np.exp(-1j * omega * td)) / (1.0 + 1j * omega * tau_s)


def delayed_feedback_H(omega: float, k_p: float, delay_s: float, f_v_hz: float) -> complex:
    """delayed_feedback_servo: q' = V (x' + k_p (x - q e^(-s d))), V = w_v / (s + w_v): H = w_v (s + k_p) / (s (s + w_v)
    + w_v k_p e^(-s d)) at omega (rad/s)."""
    wv, s = 2 * math.pi * f_v_hz, 1j * omega
    return complex(wv * (s + k_p) / (s * (s + wv) + wv * k_p * np.exp(-s * delay_s)))


@nb.njit(cache=True)
def _past(y, f):
    """y at the fractional index f (linear between samples; 0, the rest, before the start)."""
    if f <= 0.0:
        return 0.0
    k = int(math.floor(f))
    a = f - k
    return y[k] * (1.0 - a) + y[k + 1] * a


@nb.njit(cache=True)
def _delayed_feedback(x, xd, dt, kp, nd, wv):
    """A host loop on a velocity interface: the velocity command x' + k_p (x - q(t - d)) (the state read d = nd dt
    late, interpolated; at rest, 0, before the start) to the drive's first-order velocity loop, v' = w_v (u - v),
    q' = v; midpoint steps (x, x' linear between samples) from rest."""
    y = np.zeros_like(x)
    q, v = 0.0, 0.0
    for i in range(1, len(x)):
        a0 = wv * (xd[i - 1] + kp * (x[i - 1] - _past(y, i - 1 - nd)) - v)
        vm = v + 0.5 * dt * a0    # (the rates depend on the past q only)
        am = wv * (0.5 * (xd[i - 1] + xd[i]) + kp * (0.5 * (x[i - 1] + x[i]) - _past(y, i - 0.5 - nd)) - vm)
        q, v = q + dt * vm, v + dt * am
        y[i] = q
    return y


@nb.njit(cache=True)
def _bounded_accel(q, v, x, xd, xdd, kp, kd, a_max, inv_v0):
    """The cascade's acceleration x'' + k_d (x' - q') + k_p (x - q), clipped to [-a_max (1 + q' / v0), a_max (1 -
    q' / v0)]."""
    a = xdd + kd * (xd - v) + kp * (x - q)
    hi = a_max * (1.0 - v * inv_v0)
    lo = -a_max * (1.0 + v * inv_v0)
    return min(max(a, lo), hi)


@nb.njit(cache=True)
def _torque_limited(x, xd, xdd, dt, kp, kd, a_max, inv_v0):
    """q'' = x'' + k_d (x' - q') + k_p (x - q) (a cascade with the trajectory's velocity and acceleration fed
    forward: exact tracking while it can), bounded by what the drive gives, [-a_max (1 + q' / v0), a_max (1 - q' /
    v0)] (inv_v0 = 1 / v0; 0: a flat current limit); midpoint steps (inputs linear between samples) from rest."""
    y = np.zeros_like(x)
    q, v = 0.0, 0.0
    for i in range(1, len(x)):
        a0 = _bounded_accel(q, v, x[i - 1], xd[i - 1], xdd[i - 1], kp, kd, a_max, inv_v0)
        qm, vm = q + 0.5 * dt * v, v + 0.5 * dt * a0
        am = _bounded_accel(qm, vm, 0.5 * (x[i - 1] + x[i]), 0.5 * (xd[i - 1] + xd[i]), 0.5 * (xdd[i - 1] + xdd[i]),
                            kp, kd, a_max, inv_v0)
        q, v = q + dt * vm, v + dt * am
        y[i] = q
    return y


@nb.njit(cache=True)
def _windup(x, xd, dt, kp, kv, tn, a_max):
    """A P position loop with velocity feed-forward, v_ref = x' + k_p (x - q), around a PI velocity loop whose
    output (torque / J) saturates: u = k_v e + I, e = v_ref - q', q'' = sat(u) = clip(u, -a_max, a_max), the
    integrator with back-calculation anti-windup, I' = (k_v e + sat(u) - u) / T_n (it keeps winding while the limit
    holds, unwound at its own rate); midpoint steps (x, x' linear between samples) from rest."""
    y = np.zeros_like(x)
    q, v, ig = 0.0, 0.0, 0.0
    for i in range(1, len(x)):
        e = xd[i - 1] + kp * (x[i - 1] - q) - v
        u = kv * e + ig
        a0 = min(max(u, -a_max), a_max)
        qm, vm, im = q + 0.5 * dt * v, v + 0.5 * dt * a0, ig + 0.5 * dt * (kv * e + a0 - u) / tn
        e = 0.5 * (xd[i - 1] + xd[i]) + kp * (0.5 * (x[i - 1] + x[i]) - qm) - vm
        u = kv * e + im
        am = min(max(u, -a_max), a_max)
        q, v, ig = q + dt * vm, v + dt * am, ig + dt * (kv * e + am - u) / tn
        y[i] = q
    return y


def windup_tf(p: dict, g: int) -> tuple[list, list]:
    """windup_servo's group g below its limit: H = k_v (T_n s + 1)(s + k_p) / (T_n s^3 + k_v (T_n s + 1)(s + k_p)),
    k_v = w_v, k_p = w_v / n_p, T_n = n_n / w_v (numerator, denominator, highest power first)."""
    kv = 2 * math.pi * p["f_v_hz"][g]
    kp, tn = kv / p["n_p"][g], p["n_n"][g] / kv
    num = [kv * tn, kv * (1.0 + kp * tn), kv * kp]
    return num, [tn, num[0], num[1], num[2]]


@nb.njit(cache=True)
def _window_velocity(x, dt, wv, tau, nw):
    """q'' = w_v ((x - q) / tau - v_est), v_est = (q(t) - q(t - T_w)) / T_w (T_w = nw dt; q at rest, 0, before the
    start; interpolated between samples): a velocity from a fixed counting window. Midpoint steps from rest."""
    y = np.zeros_like(x)
    q, v = 0.0, 0.0
    tw = nw * dt
    for i in range(1, len(x)):
        a0 = wv * ((x[i - 1] - q) / tau - (q - _past(y, i - 1 - nw)) / tw)
        qm, vm = q + 0.5 * dt * v, v + 0.5 * dt * a0
        am = wv * ((0.5 * (x[i - 1] + x[i]) - qm) / tau - (qm - _past(y, i - 0.5 - nw)) / tw)
        q, v = q + dt * vm, v + dt * am
        y[i] = q
    return y


def window_velocity_H(omega: float, f_v_hz: float, n_p: float, r_w: float) -> complex:
    """window_velocity_servo: (w_v / tau) / (s^2 + w_v (1 - e^(-s T_w)) / T_w + w_v / tau), tau = n_p / w_v, T_w =
    r_w / w_v, at omega (rad/s)."""
    wv, s = 2 * math.pi * f_v_hz, 1j * omega
    tau, tw = n_p / wv, r_w / wv
    return complex((wv / tau) / (s * s + wv * (1 - np.exp(-s * tw)) / tw + wv / tau))


@nb.njit(cache=True)
def _profiled_setpoint(x, dt, vmax, amax, tau):
    """A drive's online setpoint generator re-planned every step toward the streamed target x: the setpoint r's
    velocity u steered to x' + sgn(e) sqrt(2 a_max |e|) (e = x - r: the braking curve of a trapezoidal profile
    onto the target moving at its own rate), clipped to +-v_max, and changed by at most a_max dt a step; then a
    stiff first-order position loop q' = (r - q) / tau (midpoint). From rest."""
    y = np.zeros_like(x)
    r, u, q = 0.0, 0.0, 0.0
    for i in range(1, len(x)):
        xd = (x[i] - x[i - 1]) / dt
        e = x[i - 1] - r
        vd = xd + math.copysign(math.sqrt(2.0 * amax * abs(e)), e)
        vd = min(max(vd, -vmax), vmax)
        du = min(max(vd - u, -amax * dt), amax * dt)
        r0 = r
        u += du
        r += dt * u
        qm = q + 0.5 * dt * (r0 - q) / tau
        q += dt * (0.5 * (r0 + r) - qm) / tau
        y[i] = q
    return y


@nb.njit(cache=True)
def _valve_flow(x, dt, vmax, tau, nd):
    """A flow-limited actuator behind a servo valve: q' = v_max tanh((x(t - d) - q) / (v_max tau)) (the valve's
    flow saturating smoothly with its spool's opening; linear gain 1 / tau), the command reaching the valve a
    transport delay d = nd dt late (interpolated); midpoint steps from rest."""
    y = np.zeros_like(x)
    q = 0.0
    k = vmax * tau
    for i in range(1, len(x)):
        q0 = q
        xa = _past(x, i - 1 - nd)
        qm = q0 + 0.5 * dt * vmax * math.tanh((xa - q0) / k)
        xm = _past(x, i - 0.5 - nd)
        q = q0 + dt * vmax * math.tanh((xm - qm) / k)
        y[i] = q
    return y


@nb.njit(cache=True)
def _clamped_cascade(x, dt, ns, vmax, kp, kv, tn):
    """A drive's discrete cascade, every ns steps (its control period T = ns dt): the velocity command x'_k + k_p
    (x_k - q_k) (the target's velocity from its last increment fed forward) clamped to +-v_max, the velocity from
    the encoder's last increment w_k = (q_k - q_k-1) / T, a PI velocity loop u = k_v e + I, I += k_v T e / T_n,
    e = v_cmd - w_k, the torque per inertia u held over the period on the motor and load (q'' = u, exact). From
    rest; the first sample at step 0."""
    y = np.zeros_like(x)
    q, v, u, ig = 0.0, 0.0, 0.0, 0.0
    T = ns * dt
    qk_prev, xk_prev = 0.0, 0.0
    for i in range(len(x)):
        if i % ns == 0:
            vc = (x[i] - xk_prev) / T + kp * (x[i] - q)
            vc = min(max(vc, -vmax), vmax)
            e = vc - (q - qk_prev) / T
            ig += kv * T / tn * e
            u = kv * e + ig
            qk_prev, xk_prev = q, x[i]
        y[i] = q
        q += dt * v + 0.5 * dt * dt * u
        v += dt * u
    return y


@nb.njit(cache=True)
def _mesh_accel(q, v, x, xd, xdd, kp, kd, c, v_s):
    """The cascade's drive u = x'' + k_d (x' - q') + k_p (x - q) through a gear whose friction is a share c of the
    torque it carries, against the motion: u - c |u| tanh(q' / v_s)."""
    u = xdd + kd * (xd - v) + kp * (x - q)
    return u - c * abs(u) * math.tanh(v / v_s)


@nb.njit(cache=True)
def _mesh_friction(x, xd, xdd, dt, kp, kd, c, v_s):
    """q'' = u - c |u| tanh(q' / v_s), u the fed-forward cascade's drive (load-dependent mesh friction: the gear's
    efficiency 1 - c while it drives the load, its braking x (1 + c)); midpoint steps from rest."""
    y = np.zeros_like(x)
    q, v = 0.0, 0.0
    for i in range(1, len(x)):
        a0 = _mesh_accel(q, v, x[i - 1], xd[i - 1], xdd[i - 1], kp, kd, c, v_s)
        qm, vm = q + 0.5 * dt * v, v + 0.5 * dt * a0
        am = _mesh_accel(qm, vm, 0.5 * (x[i - 1] + x[i]), 0.5 * (xd[i - 1] + xd[i]), 0.5 * (xdd[i - 1] + xdd[i]),
                         kp, kd, c, v_s)
        q, v = q + dt * vm, v + dt * am
        y[i] = q
    return y


@nb.njit(cache=True)
def _at(y, f):
    """y (a uniform grid) at the fractional index f (linear; clamped at the ends)."""
    if f <= 0.0:
        return y[0]
    k = int(f)
    if k >= len(y) - 1:
        return y[len(y) - 1]
    a = f - k
    return y[k] * (1.0 - a) + y[k + 1] * a


@nb.njit(cache=True)
def _speed_scaled(x, xd, dt, vlim, ts, tau):
    """A trajectory controller with speed scaling: the trajectory's own time T runs at the rate s <= 1, s following
    min(1, min_j v_lim_j / |x_j'(T)|) through a first-order filter (time constant ts), so that no joint is asked
    for more than its limit; every joint's set-point x_j(T), then a first-order drive (time constant tau). x, xd
    (T, 4) on the grid; T kept as a fractional grid index. Returns the joints (T, 4) and s (T,)."""
    n = x.shape[0]
    out = np.zeros_like(x)
    ss = np.ones(n)
    f, s = 0.0, 1.0
    keep = math.exp(-dt / ts)
    q = np.zeros(4)
    r0 = np.empty(4)
    for i in range(1, n):
        for j in range(4):
            r0[j] = _at(x[:, j], f)
        st = 1.0
        for j in range(4):
            vj = abs(_at(xd[:, j], f))
            if vj * st > vlim[j]:
                st = vlim[j] / vj
        s = st + (s - st) * keep
        f += s
        for j in range(4):
            r1 = _at(x[:, j], f)
            qm = q[j] + 0.5 * dt * (r0[j] - q[j]) / tau
            q[j] += dt * (0.5 * (r0[j] + r1) - qm) / tau
            out[i, j] = q[j]
        ss[i] = s
    return out, ss


@nb.njit(cache=True)
def _slip_clutch(x, dt, tau, a_s):
    """A motor on a first-order loop (tau, closed on the motor's encoder) driving the joint's output through a
    friction torque limiter: the output's speed follows the motor's with its acceleration held at +-a_s (slipping
    beyond; static = kinetic), its offset from the motor never corrected; returns the output (its own encoder)."""
    y = np.zeros_like(x)
    qm, q, v = 0.0, 0.0, 0.0
    da = a_s * dt
    for i in range(1, len(x)):
        qh = qm + 0.5 * dt * (x[i - 1] - qm) / tau
        qm += dt * (0.5 * (x[i - 1] + x[i]) - qh) / tau
        vm = (x[i] - qm) / tau
        v0 = v
        v += min(max(vm - v, -da), da)
        q += 0.5 * dt * (v0 + v)
        y[i] = q
    return y


@nb.njit(cache=True)
def _stiction_cascade(x, xd, dt, kp, kv, tn, a_s, a_c, v_s):
    """The P-PI cascade with the trajectory's velocity fed forward, v_ref = x' + k_p (x - q), u = k_v e + I, I' =
    k_v e / T_n (e = v_ref - q'), on a joint with a breakaway friction: stuck (q' = 0) while |u| <= a_s, sliding
    against a_c + (a_s - a_c) exp(-(q' / v_s)^2) (a Stribeck fall from the breakaway a_s); semi-implicit Euler
    steps, a reversal within a step ends it stuck."""
    y = np.zeros_like(x)
    q, v, integ = 0.0, 0.0, 0.0
    for i in range(1, len(x)):
        e = xd[i - 1] + kp * (x[i - 1] - q) - v
        u = kv * e + integ
        integ += kv * e * dt / tn
        if not (v == 0.0 and abs(u) <= a_s):
            sv = v if v != 0.0 else u
            f = a_c + (a_s - a_c) * math.exp(-(v / v_s) ** 2) if a_s > 0.0 else 0.0
            vn = v + dt * (u - math.copysign(f, sv))
            if a_s > 0.0 and vn * sv < 0.0:
                vn = 0.0
            v = vn
        q += dt * v
        y[i] = q
    return y


def stalled_cycles(n: int, period_s: float, rate_hz: float, stall_s: float, seed: int) -> np.ndarray:
    """Which of a host's n cycles (of period_s) send no command: stalls starting at the times of a Poisson process
    of rate_hz, each lasting 0.5-1.5 x stall_s (uniform)."""
    rng = np.random.default_rng(seed)
    lost = np.zeros(n, bool)
    t, t_end = 0.0, n * period_s
    while True:
        t += rng.exponential(1.0 / rate_hz)
        if t >= t_end:
            return lost
        d = stall_s * rng.uniform(0.5, 1.5)
        lost[int(t / period_s):int(math.ceil((t + d) / period_s))] = True


@nb.njit(cache=True)
def _held_velocity(x, xd, dt, nh, i0, lost, kp, wv):
    """A host loop on a velocity interface: at its ticks (grid steps i0 + k nh) it sends x' + k_p (x - q) unless
    the tick is lost (the drive then holds the last command); the drive's velocity loop v' = w_v (u - v), q' = v,
    exact over each step."""
    y = np.zeros_like(x)
    q, v, u = 0.0, 0.0, 0.0
    keep = math.exp(-wv * dt)
    k = 0
    for i in range(1, len(x)):
        if i - 1 >= i0 and (i - 1 - i0) % nh == 0:
            if not lost[k]:
                u = xd[i - 1] + kp * (x[i - 1] - q)
            k += 1
        q += u * dt + (v - u) * (1.0 - keep) / wv
        v = u + (v - u) * keep
        y[i] = q
    return y


def hermite_reference(t: np.ndarray, cmd, update_hz: float, phase: float) -> np.ndarray:
    """A drive's cubic interpolation of streamed set-points x_k = cmd(t_k), t_k = (k + phase) / update_hz: over
    [t_k, t_k + T] the Hermite cubic from x_k-1 to x_k, its end slopes the received points' backward differences (x_k-1
    - x_k-2) / T and (x_k - x_k-1) / T (continuous in value and slope; a period late)."""
    T = 1.0 / update_hz
    t_k = (np.floor((t - phase * T) / T) + phase) * T
    a = ((t - t_k) / T)[:, None]
    xm, x0, x1 = cmd(t_k - 2 * T), cmd(t_k - T), cmd(t_k)
    a2, a3 = a * a, a * a * a
    return (2 * a3 - 3 * a2 + 1) * x0 + (a3 - 2 * a2 + a) * (x0 - xm) + (3 * a2 - 2 * a3) * x1 + (a3 - a2) * (x1 - x0)


def hermite_H(omega: float, update_hz: float) -> complex:
    """The fundamental of hermite_reference's output over its input at omega (rad/s), averaged over the phase:
    int_0^1 c(a) e^(-i w T a) da, c(a) the segment's cubic for x = e^(i w t) (z = e^(-i w T) one period back)."""
    T = 1.0 / update_hz
    z = complex(math.cos(omega * T), -math.sin(omega * T))
    a, wts = np.polynomial.legendre.leggauss(16)
    a = 0.5 * (a + 1.0)
    c = ((2 * a ** 3 - 3 * a ** 2 + 1) * z + (a ** 3 - 2 * a ** 2 + a) * (z - z * z) + (3 * a ** 2 - 2 * a ** 3)
         + (a ** 3 - a ** 2) * (1.0 - z))
    return complex(0.5 * np.sum(wts * c * np.exp(-1j * omega * T * a)))


@nb.njit(cache=True)
def _dead_time_cascade(x, xd, dt, kp, kv, tn, a_dead):
    """The P-PI cascade with the trajectory's velocity fed forward (v_ref = x' + k_p (x - q), u = k_v e + I, I' =
    k_v e / T_n, e = v_ref - q') on a voltage-mode inverter whose dead time loses +-a_dead of the drive's command
    towards zero: q'' = sgn(u) max(|u| - a_dead, 0) (crossover distortion); semi-implicit Euler steps."""
    y = np.zeros_like(x)
    q, v, integ = 0.0, 0.0, 0.0
    for i in range(1, len(x)):
        e = xd[i - 1] + kp * (x[i - 1] - q) - v
        u = kv * e + integ
        integ += kv * e * dt / tn
        if u > a_dead:
            acc = u - a_dead
        elif u < -a_dead:
            acc = u + a_dead
        else:
            acc = 0.0
        v += dt * acc
        q += dt * v
        y[i] = q
    return y


def inertia_mismatch_H(omega: float, ratio: float, f_c_hz: float) -> complex:
    """The cascade with the trajectory's acceleration fed forward through a mis-set inertia (J_hat / J = ratio):
    H = (ratio s^2 + 2 w_c s + w_c^2) / (s^2 + 2 w_c s + w_c^2) at omega (rad/s)."""
    wc, s = 2 * math.pi * f_c_hz, 1j * omega
    return (ratio * s * s + 2 * wc * s + wc * wc) / (s * s + 2 * wc * s + wc * wc)


@nb.njit(cache=True)
def _regen_bus(x, xd, xdd, dt, kp, kd, e_max, b):
    """The fed-forward cascade q'' = u, u = x'' + k_d (x' - q') + k_p (x - q), on a drive whose bus takes the braking
    energy (no braking resistor): per unit inertia the drive draws p = u q' + u^2 / b from its bus (the mechanical
    power and the winding's copper loss, b = k_t^2 / (R J)); the bus's energy e above the supply's level falls by p
    (the supply tops it up at e = 0) and rises by -p while braking charges it, up to e_max; there the drive stops
    charging it: a braking u that would charge the bus (p < 0) is not applied (u = 0), a harder one (|u| >= b |q'|,
    plugging: the winding dissipates all) is. Semi-implicit Euler steps from rest. Returns q and e."""
    y = np.zeros_like(x)
    ee = np.zeros_like(x)
    q, v, e = 0.0, 0.0, 0.0
    for i in range(1, len(x)):
        u = xdd[i - 1] + kd * (xd[i - 1] - v) + kp * (x[i - 1] - q)
        pw = u * v + u * u / b
        if pw < 0.0 and e >= e_max:
            u, pw = 0.0, 0.0
        e = min(max(e - pw * dt, 0.0), e_max)
        v += dt * u
        q += dt * v
        y[i] = q
        ee[i] = e
    return y, ee


def arm_inertia(p: dict) -> tuple[float, float, float, float, float]:
    """independent_joint_servo's arm as a planar 2-link arm (rods of mass m_link, joint 2's drive a point mass at the
    elbow, the wrist assembly a point mass at the wrist: joint 3's guide keeps it from turning, so its own inertia
    does not count): M11 = a + 2 b cos q2 + J_r1, M12 = d + b cos q2, M22 = d + J_r2 (kg m^2), J_r the rotors' inertia
    through the gears (on the diagonal only). Returns a, b, d, J_r1, J_r2."""
    l1, l2 = p["l1_m"], p["l2_m"]
    m1, m2 = p["m_link_kg"]
    me, mw = p["m_elbow_kg"], p["m_wrist_kg"]
    a = m1 * l1 * l1 / 3 + me * l1 * l1 + m2 * (l1 * l1 + l2 * l2 / 3) + mw * (l1 * l1 + l2 * l2)
    b = l1 * l2 * (m2 / 2 + mw)
    d = m2 * l2 * l2 / 3 + mw * l2 * l2
    return a, b, d, p["rotor_kg_m2"][0], p["rotor_kg_m2"][1]


def arm_mass_matrix(p: dict, q2: float) -> np.ndarray:
    """M(q2) (2, 2) of independent_joint_servo's joints 1-2 at the elbow angle q2 (absolute, rad)."""
    a, b, d, j1, j2 = arm_inertia(p)
    c = math.cos(q2)
    return np.array([[a + 2 * b * c + j1, d + b * c], [d + b * c, d + j2]])


@nb.njit(cache=True)
def _coupled_rates(q1, q2, v1, v2, X1, X2, V1, V2, A1, A2, q20, a, b, d, j1, j2, jh1, jh2, wc):
    """Joints 1-2's accelerations: M(q) q'' + c(q, q') = u, u_j = J^_j (x_j'' + 2 w_c (x_j' - q_j') + w_c^2 (x_j -
    q_j)) (each drive's own loop on its own inertia), c the Coriolis and centrifugal terms."""
    u1 = jh1 * (A1 + 2.0 * wc * (V1 - v1) + wc * wc * (X1 - q1))
    u2 = jh2 * (A2 + 2.0 * wc * (V2 - v2) + wc * wc * (X2 - q2))
    cs, sn = math.cos(q20 + q2), math.sin(q20 + q2)
    m11, m12, m22 = a + 2.0 * b * cs + j1, d + b * cs, d + j2
    h = b * sn
    r1 = u1 + h * (2.0 * v1 * v2 + v2 * v2)
    r2 = u2 - h * v1 * v1
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


@nb.njit(cache=True)
def _coupled_arm(x, xd, xdd, dt, q20, a, b, d, j1, j2, wc):
    """Joints 1-2 (displacements x (T, 2), their rates xd and accelerations xdd from the nominal pose, the elbow at
    q20) of the coupled arm under independent joint loops tuned on the nominal pose's diagonal inertias; RK4 steps
    (inputs linear between samples) from rest. Returns q (T, 2)."""
    n = x.shape[0]
    out = np.zeros((n, 2))
    jh1 = a + 2.0 * b * math.cos(q20) + j1
    jh2 = d + j2
    st = np.zeros(4)
    k = np.zeros((4, 4))
    inp = np.empty(6)
    for i in range(1, n):
        for c in range(4):
            f = 0.0 if c == 0 else (0.5 if c < 3 else 1.0)
            h = 0.0 if c == 0 else (0.5 * dt if c < 3 else dt)
            q1 = st[0] + h * k[c - 1, 0] if c else st[0]
            q2 = st[1] + h * k[c - 1, 1] if c else st[1]
            v1 = st[2] + h * k[c - 1, 2] if c else st[2]
            v2 = st[3] + h * k[c - 1, 3] if c else st[3]
            for r in range(2):
                inp[r] = x[i - 1, r] + f * (x[i, r] - x[i - 1, r])
                inp[2 + r] = xd[i - 1, r] + f * (xd[i, r] - xd[i - 1, r])
                inp[4 + r] = xdd[i - 1, r] + f * (xdd[i, r] - xdd[i - 1, r])
            a1, a2 = _coupled_rates(q1, q2, v1, v2, inp[0], inp[1], inp[2], inp[3], inp[4], inp[5], q20, a, b, d,
                                    j1, j2, jh1, jh2, wc)
            k[c, 0], k[c, 1], k[c, 2], k[c, 3] = v1, v2, a1, a2
        for r in range(4):
            st[r] += dt / 6.0 * (k[0, r] + 2.0 * k[1, r] + 2.0 * k[2, r] + k[3, r])
        out[i, 0], out[i, 1] = st[0], st[1]
    return out


def independent_joint_H(omega: float, p: dict) -> np.ndarray:
    """The linearised closed loop of independent_joint_servo's joints 1-2 at the nominal pose: q = H x, H = (M s^2 +
    J^ (2 w_c s + w_c^2))^-1 (J^ (s^2 + 2 w_c s + w_c^2)), J^ = diag(M) (2, 2 complex)."""
    M = arm_mass_matrix(p, p["q2_0_rad"])
    Jh = np.diag(np.diag(M))
    wc, s = 2 * math.pi * p["f_c_hz"], 1j * omega
    return np.linalg.solve(M * s * s + Jh * (2 * wc * s + wc * wc), Jh * (s * s + 2 * wc * s + wc * wc))


@nb.njit(cache=True)
def _gain_switching(x, xd, dt, wv, k_hi, k_lo, v_th, t_sw):
    """A P position loop with the velocity fed forward on a first-order velocity loop, q'' = w_v (x' + k (x - q) -
    q'), its gain k switched by the commanded speed: towards k_hi while |x'| >= v_th, towards k_lo below, over the
    switching time t_sw (k' = (k_target - k) / t_sw, exact over a step); midpoint steps from rest at k_lo. Returns q
    and k."""
    n = len(x)
    y = np.zeros(n)
    kk = np.zeros(n)
    q, v, k = 0.0, 0.0, k_lo
    keep = math.exp(-dt / t_sw) if t_sw > 0.0 else 0.0
    kk[0] = k
    for i in range(1, n):
        kt = k_hi if abs(xd[i - 1]) >= v_th else k_lo
        k0 = k
        k = kt + (k - kt) * keep
        km = 0.5 * (k0 + k)
        a0 = wv * (xd[i - 1] + k0 * (x[i - 1] - q) - v)
        qm, vm = q + 0.5 * dt * v, v + 0.5 * dt * a0
        am = wv * (0.5 * (xd[i - 1] + xd[i]) + km * (0.5 * (x[i - 1] + x[i]) - qm) - vm)
        q, v = q + dt * vm, v + dt * am
        y[i] = q
        kk[i] = k
    return y, kk


def gain_switching_H(omega: float, f_v_hz: float, k_p: float) -> complex:
    """gain_switching_servo at a fixed gain k: w_v (s + k) / (s^2 + w_v s + w_v k) at omega (rad/s)."""
    wv, s = 2 * math.pi * f_v_hz, 1j * omega
    return complex(wv * (s + k_p) / (s * s + wv * s + wv * k_p))


def feedforward_filter_tf(p: dict, g: int) -> tuple[np.ndarray, np.ndarray]:
    """feedforward_filter_servo's joint group g: the fed-forward cascade whose velocity and acceleration feed-forwards
    pass first-order filters T_v, T_a: H = (s^2 / (1 + s T_a) + 2 w_c s / (1 + s T_v) + w_c^2) / (s^2 + 2 w_c s +
    w_c^2), as num, den in s."""
    wc, tv, ta = 2 * math.pi * p["f_c_hz"][g], p["t_v_s"][g], p["t_a_s"][g]
    fv, fa = np.array([tv, 1.0]), np.array([ta, 1.0])
    num = np.polyadd(np.polyadd(np.polymul([1.0, 0.0, 0.0], fv), np.polymul([2 * wc, 0.0], fa)),
                     wc * wc * np.polymul(fa, fv))
    return np.trim_zeros(num, "f"), np.trim_zeros(np.polymul([1.0, 2 * wc, wc * wc], np.polymul(fa, fv)), "f")


def viscous_gear_tf(p: dict, g: int) -> tuple[list, list]:
    """viscous_gear_servo's joint group g: the fed-forward cascade on a joint with a viscous friction b q' (per
    inertia) it does not compensate: H = (s^2 + 2 w_c s + w_c^2) / (s^2 + (2 w_c + b) s + w_c^2)."""
    wc, b = 2 * math.pi * p["f_c_hz"][g], p["b_per_s"][g]
    return [1.0, 2 * wc, wc * wc], [1.0, 2 * wc + b, wc * wc]


def chord_reference(t: np.ndarray, cmd, waypoint_hz: float, phase: float) -> np.ndarray:
    """chord_waypoint_servo's reference: the command sampled at waypoints every 1 / waypoint_hz (from phase x a period),
    the points known in advance, joined by straight lines in time (a trajectory controller's linear interpolation of
    positions-only points): no delay, chords instead of the curve."""
    T = 1.0 / waypoint_hz
    tk = (np.arange(math.floor((t[0] - T) / T), math.ceil((t[-1] + T) / T) + 1) + phase) * T
    xk = cmd(tk)
    return np.column_stack([np.interp(t, tk, xk[:, j]) for j in range(xk.shape[1])])


def chord_H(omega: float, waypoint_hz: float, tau_s: float) -> complex:
    """chord_waypoint_servo's fundamental: the linear interpolation's sinc^2(w T / 2) (real: no delay) through the
    first-order loop."""
    x = omega / (2.0 * waypoint_hz)
    return (math.sin(x) / x) ** 2 / (1.0 + 1j * omega * tau_s)


def dual_loop_matrices(p: dict, g: int) -> tuple[np.ndarray, np.ndarray]:
    """dual_loop_servo's joint group g as x' = A x + B (x_cmd, x_cmd') for x = (q_m, q_m', q_l, q_l'): the motor's
    velocity loop on v_ref = x' + (x - q_l) / tau (the load's encoder), the gear a spring and a damper to the load."""
    wa = 2 * math.pi * p["f_a_hz"][g]
    wv = p["f_v_ratio"][g] * wa
    tau, r, zg = p["n_p"][g] / wv, p["inertia_ratio"][g], p["zeta_g"][g]
    gr = np.array([wa * wa, 2 * zg * wa, -wa * wa, -2 * zg * wa])
    A = np.zeros((4, 4))
    A[0, 1] = A[2, 3] = 1.0
    A[1] = (1 + r) * wv * np.array([0.0, -1.0, -1.0 / tau, 0.0]) - r * gr
    A[3] = gr
    B = np.zeros((4, 2))
    B[1] = (1 + r) * wv * np.array([1.0 / tau, 1.0])
    return A, B


@nb.njit(cache=True)
def _dual_loop(x, xd, dt, tau, wv, r, wa, zg):
    """Motor (q_m) and load (q_l) joined by the gear's spring and damper, the velocity loop on the motor, the position
    loop on the load's encoder with the velocity fed forward: q_m'' = (1 + r) w_v (x' + (x - q_l) / tau - q_m') - r g,
    q_l'' = g, g = w_a^2 (q_m - q_l) + 2 zeta_g w_a (q_m' - q_l'); midpoint steps (inputs linear between samples) from
    rest. Returns the load."""
    y = np.zeros_like(x)
    qm, vm, ql, vl = 0.0, 0.0, 0.0, 0.0
    for i in range(1, len(x)):
        g = wa * wa * (qm - ql) + 2.0 * zg * wa * (vm - vl)
        am = (1.0 + r) * wv * (xd[i - 1] + (x[i - 1] - ql) / tau - vm) - r * g
        qm2, vm2, ql2, vl2 = qm + 0.5 * dt * vm, vm + 0.5 * dt * am, ql + 0.5 * dt * vl, vl + 0.5 * dt * g
        g2 = wa * wa * (qm2 - ql2) + 2.0 * zg * wa * (vm2 - vl2)
        am2 = (1.0 + r) * wv * (0.5 * (xd[i - 1] + xd[i]) + (0.5 * (x[i - 1] + x[i]) - ql2) / tau - vm2) - r * g2
        qm, vm, ql, vl = qm + dt * vm2, vm + dt * am2, ql + dt * vl2, vl + dt * g2
        y[i] = ql
    return y


def actuate(form: str | None, p: dict | None, t: np.ndarray, cmd) -> np.ndarray:
    """Joint displacements (T, 4) from the nominal pose the arm reaches, for the command ``cmd(t) -> (T, 4)``
    (displacements, zero before the motion) on the uniform grid t. form None: the ideal arm."""
    dq = cmd(t)
    if form is None:
        return dq
    dt = float(t[1] - t[0])
    out = np.empty_like(dq)
    grp = (0, 0, 0, 1)
    if form in ("zoh_lag", "foh_lag"):
        # set-points: the command at the update instants t_k (phase drawn). A hold keeps set-point k over
        # [t_k, t_k + T]; an interpolating driver ramps from set-point k-1 to k over it. Then the first-order loop.
        T = 1.0 / p["update_hz"]
        t_k = (np.floor((t - p["hold_phase"] * T) / T) + p["hold_phase"]) * T
        if form == "zoh_lag":
            dq = cmd(t_k)
        else:
            a = ((t - t_k) / T)[:, None]
            dq = cmd(t_k - T) + a * (cmd(t_k) - cmd(t_k - T))
        for j in range(4):
            out[:, j] = _lfilter_ct([1.0], [p["tau_s"][grp[j]], 1.0], dq[:, j], dt)
        return out
    if form == "cubic_interpolated_servo":
        # the drive's own cubic interpolation of the streamed set-points, then its first-order loop
        ref = hermite_reference(t, cmd, p["update_hz"], p["hold_phase"])
        for j in range(4):
            out[:, j] = _lfilter_ct([1.0], [p["tau_s"][grp[j]], 1.0], ref[:, j], dt)
        return out
    if form == "dead_time_servo":
        dq1 = np.gradient(dq, dt, axis=0)
        for j in range(4):
            g = grp[j]
            kv = 2 * math.pi * p["f_v_hz"][g]
            out[:, j] = _dead_time_cascade(np.ascontiguousarray(dq[:, j]), np.ascontiguousarray(dq1[:, j]), dt,
                                           kv / p["n_p"][g], kv, p["n_n"][g] / kv, p["a_dead_rad_s2"][g])
        return out
    if form == "regen_bus_servo":
        # the fed-forward cascade on every joint; joint 4's small drive has no braking resistor: its bus capacitor
        # takes the braking energy, and at its over-voltage level the drive stops braking
        dq1 = np.gradient(dq, dt, axis=0)
        dq2 = np.gradient(dq1, dt, axis=0)
        for j in range(4):
            wc = 2 * math.pi * p["f_c_hz"][grp[j]]
            c = [np.ascontiguousarray(a[:, j]) for a in (dq, dq1, dq2)]
            e_max = p["e_max_rad2_s2"] if j == 3 else math.inf
            out[:, j], _ = _regen_bus(*c, dt, wc * wc, 2.0 * wc, e_max, p["b_per_s"])
        return out
    if form == "gear_ratio_servo":
        # every joint's motor tracks its command exactly (the fed-forward cascade); joint 4's gearhead's real ratio
        # differs from the nominal one the drive was given: its output turns scale x the command (output encoder)
        out[:] = dq
        out[:, 3] *= p["scale"]
        return out
    if form == "independent_joint_servo":
        # joints 1-2 each on its own loop, tuned on its own inertia at the nominal pose, on the dynamically coupled
        # arm; joint 3 passive (the guide: -(q1 + q2)); joint 4 exact (the arm's planar motion puts no torque on it)
        dq1 = np.gradient(dq, dt, axis=0)
        dq2 = np.gradient(dq1, dt, axis=0)
        a, b, d, j1, j2 = arm_inertia(p)
        q12 = _coupled_arm(*(np.ascontiguousarray(c[:, :2]) for c in (dq, dq1, dq2)), dt, p["q2_0_rad"], a, b, d, j1,
                           j2, 2 * math.pi * p["f_c_hz"])
        out[:, :2] = q12
        out[:, 2] = -(q12[:, 0] + q12[:, 1])
        out[:, 3] = dq[:, 3]
        return out
    if form == "gain_switching_servo":
        dq1 = np.gradient(dq, dt, axis=0)
        for j in range(4):
            g = grp[j]
            wv = 2 * math.pi * p["f_v_hz"][g]
            k_hi = wv / p["n_p"][g]
            out[:, j], _ = _gain_switching(np.ascontiguousarray(dq[:, j]), np.ascontiguousarray(dq1[:, j]), dt, wv,
                                           k_hi, p["low_ratio"][g] * k_hi, p["v_th_rad_s"][g], p["switch_s"])
        return out
    if form == "chord_waypoint_servo":
        # positions-only waypoints joined by straight lines (the controller has them in advance), then the drive
        ref = chord_reference(t, cmd, p["waypoint_hz"], p["waypoint_phase"])
        for j in range(4):
            out[:, j] = _lfilter_ct([1.0], [p["tau_s"][grp[j]], 1.0], ref[:, j], dt)
        return out
    if form == "dual_loop_servo":
        # the position loop on the load's encoder, the velocity loop on the motor's, a compliant gear between them
        dq1 = np.gradient(dq, dt, axis=0)
        for j in range(4):
            g = grp[j]
            wa = 2 * math.pi * p["f_a_hz"][g]
            wv = p["f_v_ratio"][g] * wa
            out[:, j] = _dual_loop(np.ascontiguousarray(dq[:, j]), np.ascontiguousarray(dq1[:, j]), dt,
                                   p["n_p"][g] / wv, wv, p["inertia_ratio"][g], wa, p["zeta_g"][g])
        return out
    if form in ("feedforward_filter_servo", "viscous_gear_servo"):
        tf = feedforward_filter_tf if form == "feedforward_filter_servo" else viscous_gear_tf
        for j in range(4):
            out[:, j] = _sos_ct(*tf(p, grp[j]), dq[:, j], dt)
        return out
    if form == "inertia_mismatch_servo":
        for j in range(4):
            g = grp[j]
            wc = 2 * math.pi * p["f_c_hz"][g]
            out[:, j] = _lfilter_ct([p["ratio"][g], 2 * wc, wc * wc], [1.0, 2 * wc, wc * wc], dq[:, j], dt)
        return out
    if form == "delay_jitter":
        d = np.full_like(t, p["delay_s"])
        amp = p["jitter_sd_s"] * math.sqrt(2.0 / 3.0)
        for f, ph in zip(p["jitter_hz"], p["jitter_phase"]):
            d += amp * np.sin(2 * math.pi * f * t + ph)
        return cmd(t - np.maximum(d, 0.0))
    if form == "zv_shaper_servo":
        # the drive's input shaper (two impulses, the second half a damped period of the mode later), then the loop
        for g, joints in ((0, (0, 1, 2)), (1, (3,))):
            a1, a2, td = zv_shaper(p["f_s_hz"][g], p["zeta_s"][g])
            shaped = a1 * dq + a2 * cmd(t - td)
            for j in joints:
                out[:, j] = _lfilter_ct([1.0], [p["tau_s"][g], 1.0], shaped[:, j], dt)
        return out
    if form == "delayed_feedback_servo":
        # the trajectory's velocity (a joint trajectory carries it) plus the position error on the state read late
        dq1 = np.gradient(dq, dt, axis=0)
        for j in range(4):
            g = grp[j]
            out[:, j] = _delayed_feedback(np.ascontiguousarray(dq[:, j]), np.ascontiguousarray(dq1[:, j]), dt,
                                          p["k_p"][g], p["delay_s"] / dt, 2 * math.pi * p["f_v_hz"][g])
        return out
    if form in ("current_limited_servo", "back_emf_servo"):
        # the trajectory's velocity and acceleration fed forward; the drive's torque bounded by its current
        # limit (flat) or its supply voltage against the back-EMF (falling with the speed)
        dq1 = np.gradient(dq, dt, axis=0)
        dq2 = np.gradient(dq1, dt, axis=0)
        for j in range(4):
            g = grp[j]
            wc = 2 * math.pi * p["f_c_hz"][g]
            if form == "current_limited_servo":
                a_max, inv_v0 = p["a_max_rad_s2"][g], 0.0
            else:
                a_max, inv_v0 = p["a_stall_rad_s2"][g], 1.0 / p["v0_rad_s"][g]
            c = [np.ascontiguousarray(a[:, j]) for a in (dq, dq1, dq2)]
            out[:, j] = _torque_limited(*c, dt, wc * wc, 2.0 * wc, a_max, inv_v0)
        return out
    if form == "windup_servo":
        dq1 = np.gradient(dq, dt, axis=0)
        for j in range(4):
            g = grp[j]
            kv = 2 * math.pi * p["f_v_hz"][g]
            out[:, j] = _windup(np.ascontiguousarray(dq[:, j]), np.ascontiguousarray(dq1[:, j]), dt, kv / p["n_p"][g],
                                kv, p["n_n"][g] / kv, p["a_max_rad_s2"][g])
        return out
    if form == "window_velocity_servo":
        for j in range(4):
            g = grp[j]
            wv = 2 * math.pi * p["f_v_hz"][g]
            out[:, j] = _window_velocity(np.ascontiguousarray(dq[:, j]), dt, wv, p["n_p"][g] / wv,
                                         p["r_w"][g] / wv / dt)
        return out
    if form == "mesh_friction_servo":
        dq1 = np.gradient(dq, dt, axis=0)
        dq2 = np.gradient(dq1, dt, axis=0)
        for j in range(4):
            g = grp[j]
            wc = 2 * math.pi * p["f_c_hz"][g]
            c = [np.ascontiguousarray(a[:, j]) for a in (dq, dq1, dq2)]
            out[:, j] = _mesh_friction(*c, dt, wc * wc, 2.0 * wc, p["c"][g], 0.02)
        return out
    if form == "speed_scaled_servo":
        vl = np.array([p["v_lim_rad_s"][g] for g in grp], float)
        q, _ = _speed_scaled(np.ascontiguousarray(dq), np.ascontiguousarray(np.gradient(dq, dt, axis=0)), dt, vl,
                             p["t_s"], p["tau_s"])
        return q
    if form == "slip_clutch_servo":
        for j in range(4):
            g = grp[j]
            out[:, j] = _slip_clutch(np.ascontiguousarray(dq[:, j]), dt, p["tau_s"][g], p["a_slip_rad_s2"][g])
        return out
    if form == "backlash_link_servo":
        # every joint's motor on a first-order loop; one link (joint 1 or 2) behind a gear with a play, coasting
        # on its own inertia inside it, the gear's stiffness beyond
        for j in range(4):
            out[:, j] = _lfilter_ct([1.0], [p["tau_s"][grp[j]], 1.0], dq[:, j], dt)
        j = p["joint"]
        ddm = np.gradient(np.gradient(out[:, j], dt), dt)
        phi, _, _ = _play_mode(np.ascontiguousarray(-ddm), dt, 2 * math.pi * p["f_g_hz"], p["zeta"], p["gap_rad"])
        out[:, j] += phi
        return out
    if form == "dragging_brake_servo":
        # the P-PI cascade on every joint; one joint's (1 or 2) holding brake drags: it sticks and breaks away
        dq1 = np.gradient(dq, dt, axis=0)
        for j in range(4):
            g = grp[j]
            kv = 2 * math.pi * p["f_v_hz"][g]
            a_s = p["a_s_rad_s2"] if j == p["joint"] else 0.0
            out[:, j] = _stiction_cascade(np.ascontiguousarray(dq[:, j]), np.ascontiguousarray(dq1[:, j]), dt,
                                          kv / p["n_p"][g], kv, p["n_n"][g] / kv, a_s, p["kinetic"] * a_s,
                                          p["v_s_rad_s"])
        return out
    if form == "host_stall_servo":
        # one host cycle commands every joint: a stalled host leaves all of them at their last velocity
        nh = max(1, int(round(1.0 / (p["host_hz"] * dt))))
        i0 = int(p["host_phase"] * nh)
        lost = stalled_cycles((len(t) - i0) // nh + 1, nh * dt, p["stall_rate_hz"], p["stall_s"], p["seed"])
        dq1 = np.gradient(dq, dt, axis=0)
        for j in range(4):
            out[:, j] = _held_velocity(np.ascontiguousarray(dq[:, j]), np.ascontiguousarray(dq1[:, j]), dt, nh, i0,
                                       lost, p["k_p"], 2 * math.pi * p["f_v_hz"][grp[j]])
        return out
    if form == "profiled_setpoint_servo":
        for j in range(4):
            g = grp[j]
            out[:, j] = _profiled_setpoint(np.ascontiguousarray(dq[:, j]), dt, p["v_max_rad_s"][g],
                                           p["a_max_rad_s2"][g], p["tau_s"][g])
        return out
    if form == "valve_flow_servo":
        for j in range(4):
            g = grp[j]
            out[:, j] = _valve_flow(np.ascontiguousarray(dq[:, j]), dt, p["v_max_rad_s"][g], p["tau_s"][g],
                                    p["delay_s"] / dt)
        return out
    if form == "clamped_cascade_servo":
        ns = max(1, int(round(1.0 / (p["rate_hz"] * dt))))
        for j in range(4):
            g = grp[j]
            kv = 2 * math.pi * p["f_v_hz"][g]
            out[:, j] = _clamped_cascade(np.ascontiguousarray(dq[:, j]), dt, ns, p["v_max_rad_s"][g],
                                         kv / p["n_p"][g], kv, p["n_n"][g] / kv)
        return out
    if form == "delayed_digital_servo":
        # the loop samples at 1 / T from a drawn phase; the joint moves at a constant speed over each period
        T = 1.0 / p["servo_hz"]
        t_s = t[0] + (p["servo_phase"] + np.arange(int((t[-1] - t[0]) / T) + 2)) * T
        xs = cmd(t_s)
        for j in range(4):
            qs = _delayed_digital_loop(np.ascontiguousarray(xs[:, j]), T / p["tau_s"][grp[j]])
            out[:, j] = np.interp(t, t_s, qs)
        return out
    if form == "reference_smoothing_servo":
        for j in range(4):
            g = grp[j]
            out[:, j] = _lfilter_ct([1.0], [p["tau_s"][g], 1.0], moving_average(dq[:, j], dt, p["window_s"][g]), dt)
        return out
    if form in ("notch_cascade_servo", "dob_servo"):
        # the trajectory's velocity and acceleration (a joint trajectory carries them), fed forward
        dq1 = np.gradient(dq, dt, axis=0)
        dq2 = np.gradient(dq1, dt, axis=0)
        for j in range(4):
            c = [np.ascontiguousarray(a[:, j]) for a in (dq, dq1, dq2)]
            if form == "notch_cascade_servo":
                out[:, j] = _notch_cascade(*c, dt, *notch_gains(p, grp[j]))
            else:
                out[:, j] = _dob(*c, dt, *dob_gains(p, grp[j]), DOB_FRICTION_V_S)
        return out
    for j in range(4):
        g = grp[j]
        amp = float(np.max(np.abs(dq[:, j])))   # the joint's commanded amplitude (play, band, step scale with it)
        if form == "servo2_resonant":
            out[:, j] = _mode2(dq[:, j], p["f_n_hz"][g], p["zeta"][g], dt)
        elif form == "lag3":
            tau = p["tau_s"][g]
            out[:, j] = _lfilter_ct([1.0], [tau ** 3, 3 * tau ** 2, 3 * tau, 1.0], dq[:, j], dt)
        elif form == "slew_limited":
            out[:, j] = _slew(np.ascontiguousarray(dq[:, j]), dt, p["tau_s"][g], p["v_max_rad_s"][g])
        elif form == "backlash_lag":
            tau = p["tau_s"][g]
            lag = _lfilter_ct([1.0], [tau, 1.0], dq[:, j], dt)
            out[:, j] = _play(np.ascontiguousarray(lag), p["play_frac"][g] * 2.0 * amp)
        elif form == "deadband_servo":
            out[:, j] = _deadband(np.ascontiguousarray(dq[:, j]), dt, p["tau_s"][g], p["band_frac"][g] * amp)
        elif form == "stepper_servo2":
            step = p["step_frac"][g] * amp
            steps = np.round(dq[:, j] / step) * step if step > 0 else dq[:, j]
            out[:, j] = _mode2(steps, p["f_n_hz"][g], p["zeta"][g], dt)
        elif form == "cogging_servo":
            out[:, j] = _cogging(np.ascontiguousarray(dq[:, j]), dt, p["tau_s"][g], 2 * math.pi * p["f_v_hz"],
                                 p["a_cog_rad_s2"][g], p["detents"][g] * p["gear"][g], p["cog_phase"][j])
        elif form == "gear_mesh_mode":
            # the loop (closed on the motor) moves the gear; the output gear's tooth mesh adds its transmission
            # error, periodic in the joint angle with the tooth count; the load follows through its mode
            lag = _lfilter_ct([1.0], [p["tau_s"][g], 1.0], dq[:, j], dt)
            ph = p["te_phase"][j]
            te = p["te_rad"][g] * (np.sin(p["teeth"][g] * lag + ph) - math.sin(ph))
            out[:, j] = _mode2(lag + te, p["f_n_hz"][g], p["zeta"][g], dt)
        elif form == "encoder_quantized_servo":
            tau = p["tau_s"][g]
            out[:, j] = _quantized_pi(np.ascontiguousarray(dq[:, j]), dt, tau, p["ti_per_tau"][g] * tau,
                                      2 * math.pi * p["f_v_hz"], p["quant_frac"][g] * amp, p["enc_phase"][j],
                                      1.0 / p["servo_hz"])
        elif form == "feedforward_servo":
            wv, tau = 2 * math.pi * p["f_v_hz"], p["tau_s"][g]
            out[:, j] = _lfilter_ct([wv * p["k_ff"][g], wv / tau], [1.0, wv, wv / tau], dq[:, j], dt)
        elif form == "friction_comp_servo":
            a_f = p["a_f_rad_s2"][g]
            out[:, j] = _friction_servo(np.ascontiguousarray(dq[:, j]), dt, p["tau_s"][g], 2 * math.pi * p["f_v_hz"],
                                        a_f, p["k_comp"][g] * a_f)
        elif form == "pid_torque_servo":
            wc = 2 * math.pi * p["f_c_hz"][g]
            out[:, j] = _pid_torque(np.ascontiguousarray(dq[:, j]), dt, wc * wc, wc ** 3 / p["n_i"][g],
                                    2 * p["zeta"][g] * wc, 1.0 / (p["n_f"][g] * wc))
        elif form == "velocity_filter_servo":
            out[:, j] = _lfilter_ct(*velocity_filter_tf(p, g), dq[:, j], dt)
        elif form == "pi_velocity_servo":
            out[:, j] = _lfilter_ct(*pi_velocity_tf(p, g), dq[:, j], dt)
        elif form == "two_mass_servo":
            out[:, j] = _two_mass(np.ascontiguousarray(dq[:, j]), dt, p["tau_s"][g], 2 * math.pi * p["f_v_hz"][g],
                                  p["inertia_ratio"][g], 2 * math.pi * p["f_a_hz"][g], p["zeta_g"][g])
        else:
            raise ValueError(f"{form!r} is not an actuation form")
    return out


# ---- plate compliance -----------------------------------------------------------------------------------

@nb.njit(cache=True)
def _mode(force, dt, wn, zeta):
    """u'' + 2 zeta wn u' + wn^2 u = force(t) from rest (RK2 midpoint, force linear between samples).
    Returns u, u', u''."""
    n = len(force)
    u = np.zeros(n)
    du = np.zeros(n)
    ddu = np.zeros(n)
    for i in range(1, n):
        f0 = force[i - 1]
        fm = 0.5 * (force[i - 1] + force[i])
        a0 = f0 - 2 * zeta * wn * du[i - 1] - wn * wn * u[i - 1]
        um = u[i - 1] + 0.5 * dt * du[i - 1]
        vm = du[i - 1] + 0.5 * dt * a0
        am = fm - 2 * zeta * wn * vm - wn * wn * um
        u[i] = u[i - 1] + dt * vm
        du[i] = du[i - 1] + dt * am
        ddu[i] = force[i] - 2 * zeta * wn * du[i] - wn * wn * u[i]
    ddu[0] = force[0]
    return u, du, ddu


@nb.njit(cache=True)
def _modes2(f1, f2, dt, A0, A1):
    """y'' = (f1, f2) - A1 y' - A0 y for y = (u, phi) from rest (RK2 midpoint, forcing linear between samples), the
    mass matrix already taken out (A0 = M^-1 K, A1 = M^-1 C). Returns y, y', y'' (n, 2) each."""
    n = len(f1)
    y = np.zeros((n, 2))
    dy = np.zeros((n, 2))
    ddy = np.zeros((n, 2))
    a0 = np.empty(2)
    am = np.empty(2)
    ym = np.empty(2)
    vm = np.empty(2)
    for i in range(1, n):
        fa = (f1[i - 1], f2[i - 1])
        fm = (0.5 * (f1[i - 1] + f1[i]), 0.5 * (f2[i - 1] + f2[i]))
        for r in range(2):
            a0[r] = fa[r] - A1[r, 0] * dy[i - 1, 0] - A1[r, 1] * dy[i - 1, 1] - A0[r, 0] * y[i - 1, 0] \
                - A0[r, 1] * y[i - 1, 1]
        for r in range(2):
            ym[r] = y[i - 1, r] + 0.5 * dt * dy[i - 1, r]
            vm[r] = dy[i - 1, r] + 0.5 * dt * a0[r]
        for r in range(2):
            am[r] = fm[r] - A1[r, 0] * vm[0] - A1[r, 1] * vm[1] - A0[r, 0] * ym[0] - A0[r, 1] * ym[1]
        for r in range(2):
            y[i, r] = y[i - 1, r] + dt * vm[r]
            dy[i, r] = dy[i - 1, r] + dt * am[r]
        for r in range(2):
            ddy[i, r] = (f1[i], f2[i])[r] - A1[r, 0] * dy[i, 0] - A1[r, 1] * dy[i, 1] - A0[r, 0] * y[i, 0] \
                - A0[r, 1] * y[i, 1]
    ddy[0, 0], ddy[0, 1] = f1[0], f2[0]
    return y, dy, ddy


@nb.njit(cache=True)
def _hardening_mode(force, dt, wn, zeta, phi_h):
    """u'' + 2 zeta wn u' + wn^2 (u + u^3 / phi_h^2) = force(t) from rest (a hardening spring whose secant
    stiffness doubles at u = phi_h); RK4, force linear between samples. Returns u, u', u''."""
    n = len(force)
    u = np.zeros(n)
    du = np.zeros(n)
    ddu = np.zeros(n)
    c = 1.0 / (phi_h * phi_h)
    for i in range(1, n):
        q, v = u[i - 1], du[i - 1]
        f0, f1 = force[i - 1], force[i]
        fm = 0.5 * (f0 + f1)
        a1 = f0 - 2 * zeta * wn * v - wn * wn * (q + c * q ** 3)
        q2, v2 = q + 0.5 * dt * v, v + 0.5 * dt * a1
        a2 = fm - 2 * zeta * wn * v2 - wn * wn * (q2 + c * q2 ** 3)
        q3, v3 = q + 0.5 * dt * v2, v + 0.5 * dt * a2
        a3 = fm - 2 * zeta * wn * v3 - wn * wn * (q3 + c * q3 ** 3)
        q4, v4 = q + dt * v3, v + dt * a3
        a4 = f1 - 2 * zeta * wn * v4 - wn * wn * (q4 + c * q4 ** 3)
        u[i] = q + dt / 6.0 * (v + 2 * v2 + 2 * v3 + v4)
        du[i] = v + dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
        ddu[i] = f1 - 2 * zeta * wn * du[i] - wn * wn * (u[i] + c * u[i] ** 3)
    ddu[0] = force[0]
    return u, du, ddu


@nb.njit(cache=True)
def _jenkins_mode(force, dt, wn, zeta, r, phi_y):
    """The torsional mode through a clamp that micro-slips (a Jenkins element: a spring of share r of the stuck
    stiffness in series with a Coulomb slider, in parallel with the rest): phi'' + 2 zeta w_n phi' + (1 - r) w_n^2
    phi + z = force, z the slider branch's force per inertia, z' = r w_n^2 phi' but held at +-z_y = +-r w_n^2 phi_y
    while it slips (a return mapping each step); midpoint steps from rest. Returns phi, phi', phi'', z."""
    n = len(force)
    u = np.zeros(n)
    du = np.zeros(n)
    ddu = np.zeros(n)
    zz = np.zeros(n)
    k1, k2 = (1.0 - r) * wn * wn, r * wn * wn
    zy = k2 * phi_y
    c = 2.0 * zeta * wn
    z = 0.0
    for i in range(1, n):
        a0 = force[i - 1] - c * du[i - 1] - k1 * u[i - 1] - z
        um = u[i - 1] + 0.5 * dt * du[i - 1]
        vm = du[i - 1] + 0.5 * dt * a0
        zm = min(max(z + k2 * (um - u[i - 1]), -zy), zy)
        am = 0.5 * (force[i - 1] + force[i]) - c * vm - k1 * um - zm
        u[i] = u[i - 1] + dt * vm
        du[i] = du[i - 1] + dt * am
        z = min(max(z + k2 * (u[i] - u[i - 1]), -zy), zy)
        zz[i] = z
        ddu[i] = force[i] - c * du[i] - k1 * u[i] - z
    ddu[0] = force[0]
    return u, du, ddu, zz


@nb.njit(cache=True)
def _play_force(phi, dphi, wn, zeta, gap):
    """The keyed hub's restoring force per inertia: none inside the clearance |phi| <= gap (the plate free on the
    bar), the key's stiffness and damping beyond it."""
    if phi > gap:
        return wn * wn * (phi - gap) + 2.0 * zeta * wn * dphi
    if phi < -gap:
        return wn * wn * (phi + gap) + 2.0 * zeta * wn * dphi
    return 0.0


@nb.njit(cache=True)
def _play_mode(force, dt, wn, zeta, gap):
    """phi'' + r(phi, phi') = force from rest, r the clearance's piecewise law (_play_force); midpoint steps.
    Returns phi, phi', phi''."""
    n = len(force)
    u = np.zeros(n)
    du = np.zeros(n)
    ddu = np.zeros(n)
    for i in range(1, n):
        a0 = force[i - 1] - _play_force(u[i - 1], du[i - 1], wn, zeta, gap)
        um = u[i - 1] + 0.5 * dt * du[i - 1]
        vm = du[i - 1] + 0.5 * dt * a0
        am = 0.5 * (force[i - 1] + force[i]) - _play_force(um, vm, wn, zeta, gap)
        u[i] = u[i - 1] + dt * vm
        du[i] = du[i - 1] + dt * am
        ddu[i] = force[i] - _play_force(u[i], du[i], wn, zeta, gap)
    ddu[0] = force[0]
    return u, du, ddu


@nb.njit(cache=True)
def _zener_mode(force, dt, w0, w1, tau):
    """phi'' + w0^2 phi + w1^2 (phi - z) = force, z' = (phi - z) / tau from rest (a standard linear solid: the
    relaxed spring w0^2 and a Maxwell branch w1^2 relaxing with tau); midpoint steps. Returns phi, phi', phi''."""
    n = len(force)
    u = np.zeros(n)
    du = np.zeros(n)
    ddu = np.zeros(n)
    z = 0.0
    k0, k1 = w0 * w0, w1 * w1
    for i in range(1, n):
        a0 = force[i - 1] - k0 * u[i - 1] - k1 * (u[i - 1] - z)
        um = u[i - 1] + 0.5 * dt * du[i - 1]
        vm = du[i - 1] + 0.5 * dt * a0
        zm = z + 0.5 * dt * (u[i - 1] - z) / tau
        am = 0.5 * (force[i - 1] + force[i]) - k0 * um - k1 * (um - zm)
        u[i] = u[i - 1] + dt * vm
        du[i] = du[i - 1] + dt * am
        z += dt * (um - zm) / tau
        ddu[i] = force[i] - k0 * u[i] - k1 * (u[i] - z)
    ddu[0] = force[0]
    return u, du, ddu


@nb.njit(cache=True)
def _grommet_mode(force, dt, wn, eta, phi0):
    """phi'' + wn^2 (phi + eta |phi| sgn(phi')) = force from phi0 at rest (Reid's rate-independent hysteretic
    damping: the spring stiffer by eta twisting away from 0, softer by eta returning); midpoint steps. Returns phi,
    phi', phi''."""
    n = len(force)
    u = np.zeros(n)
    du = np.zeros(n)
    ddu = np.zeros(n)
    k = wn * wn
    u[0] = phi0
    for i in range(1, n):
        a0 = force[i - 1] - k * (u[i - 1] + eta * abs(u[i - 1]) * np.sign(du[i - 1]))
        um = u[i - 1] + 0.5 * dt * du[i - 1]
        vm = du[i - 1] + 0.5 * dt * a0
        am = 0.5 * (force[i - 1] + force[i]) - k * (um + eta * abs(um) * np.sign(vm))
        u[i] = u[i - 1] + dt * vm
        du[i] = du[i - 1] + dt * am
        ddu[i] = force[i] - k * (u[i] + eta * abs(u[i]) * np.sign(du[i]))
    ddu[0] = force[0] - k * phi0
    return u, du, ddu


@nb.njit(cache=True)
def _seal_mode(th, dth, ddth, dt, wn, zeta, a_f):
    """The plate's absolute roll p on the bar's torsion (w_n, zeta) from the joint's roll th, dragged by a Coulomb
    torque a_f (per unit inertia) on its own roll rate: p'' = -w_n^2 (p - th) - 2 zeta w_n (p' - th') - a_f sgn(p'),
    held (p' = 0) while the bar's torque on it stays within a_f (Karnopp's stick band); semi-implicit Euler steps from
    rest, stuck. Returns phi = p - th, phi', phi''."""
    n = len(th)
    phi = np.zeros(n)
    dphi = np.zeros(n)
    ddphi = np.zeros(n)
    pa, va = th[0], 0.0
    stuck = True
    c = 2.0 * zeta * wn
    k = wn * wn
    for i in range(1, n):
        s = -k * (pa - th[i - 1]) - c * (va - dth[i - 1])
        if stuck:
            if abs(s) <= a_f:
                acc = 0.0
            else:
                stuck = False
                acc = s - math.copysign(a_f, s)
        else:
            acc = s - math.copysign(a_f, va)
        vn = va + dt * acc
        if not stuck and va != 0.0 and vn * va < 0.0:
            vn = 0.0          # the roll rate passes through zero: held there while the bar's torque is within a_f
            stuck = True
        elif not stuck and va == 0.0 and vn == 0.0:
            stuck = True
        va = vn
        pa += dt * va
        phi[i] = pa - th[i]
        dphi[i] = va - dth[i]
        ddphi[i] = acc - ddth[i]
    ddphi[0] = -ddth[0]
    return phi, dphi, ddphi


@nb.njit(cache=True)
def _belt_force(phi, dphi, wn, zeta, phi_s):
    """The belt's restoring force per inertia: both spans taut (w_n^2 phi, 2 zeta w_n phi') within +-phi_s, the slack
    span carrying nothing beyond (half the stiffness and damping from there, the force continuous)."""
    if phi > phi_s:
        return wn * wn * (phi_s + 0.5 * (phi - phi_s)) + zeta * wn * dphi
    if phi < -phi_s:
        return wn * wn * (-phi_s + 0.5 * (phi + phi_s)) + zeta * wn * dphi
    return wn * wn * phi + 2.0 * zeta * wn * dphi


@nb.njit(cache=True)
def _belt_mode(force, dt, wn, zeta, phi_s, phi0):
    """phi'' + r(phi, phi') = force from phi0 at rest, r the slack belt's bilinear law (_belt_force); midpoint
    steps. Returns phi, phi', phi''."""
    n = len(force)
    u = np.zeros(n)
    du = np.zeros(n)
    ddu = np.zeros(n)
    u[0] = phi0
    for i in range(1, n):
        a0 = force[i - 1] - _belt_force(u[i - 1], du[i - 1], wn, zeta, phi_s)
        um = u[i - 1] + 0.5 * dt * du[i - 1]
        vm = du[i - 1] + 0.5 * dt * a0
        am = 0.5 * (force[i - 1] + force[i]) - _belt_force(um, vm, wn, zeta, phi_s)
        u[i] = u[i - 1] + dt * vm
        du[i] = du[i - 1] + dt * am
        ddu[i] = force[i] - _belt_force(u[i], du[i], wn, zeta, phi_s)
    ddu[0] = force[0] - _belt_force(phi0, 0.0, wn, zeta, phi_s)
    return u, du, ddu


@nb.njit(cache=True)
def _float_acc(u, du, acc, gap, wn, zeta):
    """The hub's acceleration on the bar without the bore's friction: the drive acc, and beyond the end float +-gap
    the stop's linear (Kelvin-Voigt) contact."""
    if u > gap:
        return acc - (wn * wn * (u - gap) + 2.0 * zeta * wn * du)
    if u < -gap:
        return acc - (wn * wn * (u + gap) + 2.0 * zeta * wn * du)
    return acc


@nb.njit(cache=True)
def _end_float(acc, dt, gap, wn, zeta, a_f):
    """The plate's hub sliding along the bar within its end float +-gap: u'' = acc - a_f sgn(u') - the stops'
    contact (_float_acc), held by the bore's friction a_f (u' = 0) while the rest of its acceleration stays within
    a_f; midpoint steps from rest at u = 0, a slide that the friction stops within a step stuck there. Returns u,
    u', u''."""
    n = len(acc)
    u = np.zeros(n)
    du = np.zeros(n)
    ddu = np.zeros(n)
    x, v = 0.0, 0.0
    for i in range(1, n):
        a0 = _float_acc(x, v, acc[i - 1], gap, wn, zeta)
        if v == 0.0 and abs(a0) <= a_f:
            ddu[i] = 0.0      # stuck in the bore
        else:
            sg = (1.0 if v > 0.0 else -1.0) if v != 0.0 else (1.0 if a0 > 0.0 else -1.0)
            xm = x + 0.5 * dt * v
            vm = v + 0.5 * dt * (a0 - a_f * sg)
            am = _float_acc(xm, vm, 0.5 * (acc[i - 1] + acc[i]), gap, wn, zeta) - a_f * sg
            x += dt * vm
            vn = v + dt * am
            if a_f > 0.0 and sg * vn < 0.0:
                vn = 0.0      # the friction stopped the slide within the step
            ddu[i] = (vn - v) / dt
            v = vn
        u[i] = x
        du[i] = v
    return u, du, ddu


def zener_H(omega: float, p: dict) -> complex:
    """The zener bushing's twist over the joint's roll, phi / Theta_joint, at omega (rad/s)."""
    w0 = 2 * math.pi * p["f_0_hz"]
    k1 = w0 * w0 * (p["stiffening"] ** 2 - 1.0)
    s = 1j * omega
    return omega * omega / (w0 * w0 + k1 * s * p["tau_s"] / (1.0 + s * p["tau_s"]) - omega * omega)


def coupled_modes_matrices(p: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C, K (per unit mass) of bar_coupled_modes for y = (u, phi)."""
    wb, wt, e, r2 = 2 * math.pi * p["f_b_hz"], 2 * math.pi * p["f_t_hz"], p["e_m"], p["r_g_m"] ** 2
    M = np.array([[1.0, e], [e, r2]])
    C = np.diag([2 * p["zeta_b"] * wb, r2 * 2 * p["zeta_t"] * wt])
    K = np.diag([wb * wb, r2 * wt * wt])
    return M, C, K


def wrist_modes_matrices(p: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C, K (per unit of the X-moving mass) of wrist_pitch_modes for y = (u, delta): u along X on joints 1-2's
    gears, delta the distal assembly's pitch about joint 3 on its gear; the assembly (a fraction mu of the moving mass)
    has its centre of mass d below joint 3's axis and a radius of gyration r about it."""
    wu, wp, mu, d, r2 = 2 * math.pi * p["f_u_hz"], 2 * math.pi * p["f_p_hz"], p["mu"], p["d_m"], p["r_m"] ** 2
    M = np.array([[1.0, -mu * d], [-mu * d, mu * r2]])
    C = np.diag([2 * p["zeta_u"] * wu, mu * r2 * 2 * p["zeta_p"] * wp])
    K = np.diag([wu * wu, mu * r2 * wp * wp])
    return M, C, K


def coupling_chain_matrices(p: dict) -> tuple[np.ndarray, np.ndarray]:
    """coupling_torsion_chain's A0 = M^-1 K, A1 = M^-1 C for y = (hub, plate) twists from the joint: the motor's
    elastomer coupling (k1, c1) to the bar's hub (inertia I1), the bar's torsion (k2, c2) from the hub to the plate (I2);
    w_c^2 = k1 / (I1 + I2) (the coupling with the bar rigid), w_b^2 = k2 / I2 (the bar with the hub held), r = I1 /
    I2, c1 = 2 zeta_c w_c (I1 + I2), c2 = 2 zeta_b w_b I2."""
    wc, wb, r = 2 * math.pi * p["f_c_hz"], 2 * math.pi * p["f_b_hz"], p["inertia_ratio"]

    def mat(a, b):   # a = k1 / (I1 + I2) (or c1's), b = k2 / I2 (or c2's)
        return np.array([[a * (1 + r) / r + b / r, -b / r], [-b, b]])
    return mat(wc * wc, wb * wb), mat(2 * p["zeta_c"] * wc, 2 * p["zeta_b"] * wb)


def _add_derivs(out: np.ndarray, col: int, val, d1, d2) -> None:
    """Add a motion and its two derivatives to the trajectory's column col (value, col + 5, col + 10)."""
    out[:, col] += val
    out[:, col + 5] += d1
    out[:, col + 10] += d2


def plate_trajectory(t: np.ndarray, X: np.ndarray, theta: np.ndarray, form: str | None = None, p: dict | None = None,
                     bar_length_m: float = 0.5, tilt_deg: float = 0.0, vibration: dict | None = None,
                     raised_m: float = 0.0, roll_offset_rad: float = 0.0) -> np.ndarray:
    """Rows (X, Y, Z, Theta, beta, first derivatives, second derivatives) of the plate top surface on the grid t
    from the joint-side X, Theta; with a compliance form the plate moves off the joints; vibration (plate_vibration's
    parameters) adds an external vertical vibration; raised_m (raised_plate) puts the top surface that far above the
    bar's axis, so that it swings about the axis as Theta turns; roll_offset_rad (theta_zero_offset) turns the plate
    that much further about the bar than the joint says."""
    dt = float(t[1] - t[0])
    out = np.zeros((len(t), 15))
    dX = np.gradient(X, dt)
    ddX = np.gradient(dX, dt)
    dth = np.gradient(theta, dt)
    ddth = np.gradient(dth, dt)
    out[:, 0], out[:, 5], out[:, 10] = X, dX, ddX
    out[:, 3], out[:, 8], out[:, 13] = theta, dth, ddth
    out[:, 4] = tilt_deg * math.pi / 180.0
    if roll_offset_rad:
        out[:, 3] += roll_offset_rad
    if form == "torsion_kv":
        wn = 2 * math.pi * p["f_c_hz"]
        phi, dphi, ddphi = _mode(np.ascontiguousarray(-ddth), dt, wn, p["zeta"])
        _add_derivs(out, 3, phi, dphi, ddphi)
    elif form == "torsion_offset":
        wn = 2 * math.pi * p["f_c_hz"]
        drive = -(ddth + p["e_m"] / p["r_g_m"] ** 2 * ddX)
        phi, dphi, ddphi = _mode(np.ascontiguousarray(drive), dt, wn, p["zeta"])
        _add_derivs(out, 3, phi, dphi, ddphi)
    elif form == "bar_bending":
        wn = 2 * math.pi * p["f_b_hz"]
        u, du, ddu = _mode(np.ascontiguousarray(-(p["e_m"] * ddth + p["s"] * ddX)), dt, wn, p["zeta"])
        k = -1.5 / bar_length_m
        out[:, 2], out[:, 7], out[:, 12] = u, du, ddu
        out[:, 4] += k * u
        out[:, 9] += k * du
        out[:, 14] += k * ddu
    elif form == "bar_coupled_modes":
        # base acceleration in (u, phi): the misalignment's s X'' at the bar tip, Theta''; forcing -M a_base, so
        # y'' = -a_base - M^-1 (C y' + K y)
        M, C, K = coupled_modes_matrices(p)
        Mi = np.linalg.inv(M)
        y, dy, ddy = _modes2(np.ascontiguousarray(-p["s"] * ddX), np.ascontiguousarray(-ddth), dt, Mi @ K, Mi @ C)
        k = -1.5 / bar_length_m
        out[:, 2], out[:, 7], out[:, 12] = y[:, 0], dy[:, 0], ddy[:, 0]
        out[:, 4] += k * y[:, 0]
        out[:, 9] += k * dy[:, 0]
        out[:, 14] += k * ddy[:, 0]
        _add_derivs(out, 3, y[:, 1], dy[:, 1], ddy[:, 1])
    elif form == "plate_rocking":
        wn = 2 * math.pi * p["f_r_hz"]
        b, db, ddb = _mode(np.ascontiguousarray(-p["h_m"] / p["r_y_m"] ** 2 * ddX), dt, wn, p["zeta"])
        _add_derivs(out, 4, b, db, ddb)
    elif form == "hardening_mount":
        wn = 2 * math.pi * p["f_0_hz"]
        phi, dphi, ddphi = _hardening_mode(np.ascontiguousarray(-ddth), dt, wn, p["zeta"], p["phi_h_rad"])
        _add_derivs(out, 3, phi, dphi, ddphi)
    elif form == "bar_sway":
        # the bar's lateral (horizontal) bending mode, loaded by the plate's mass h above the bar's axis as it turns
        wn = 2 * math.pi * p["f_s_hz"]
        v, dv, ddv = _mode(np.ascontiguousarray(-p["h_m"] * ddth), dt, wn, p["zeta"])
        _add_derivs(out, 1, v, dv, ddv)
    elif form == "arm_axial_mode":
        # the distal arm on the compliance of joints 1-2's gears along X (motor-side encoders): base-excited
        wn = 2 * math.pi * p["f_a_hz"]
        u, du, ddu = _mode(np.ascontiguousarray(-ddX), dt, wn, p["zeta"])
        _add_derivs(out, 0, u, du, ddu)
    elif form == "table_rocking":
        # the arm's base rocking about y on its table, driven by the reaction of the distal arm's X'': the plate l
        # out and h up from the rocking axis moves by (h psi, 0, -l psi) and pitches by psi
        wn = 2 * math.pi * p["f_t_hz"]
        psi, dpsi, ddpsi = _mode(np.ascontiguousarray(-p["kappa_per_m"] * ddX), dt, wn, p["zeta"])
        _add_derivs(out, 0, p["h_m"] * psi, p["h_m"] * dpsi, p["h_m"] * ddpsi)
        _add_derivs(out, 2, -p["l_m"] * psi, -p["l_m"] * dpsi, -p["l_m"] * ddpsi)
        _add_derivs(out, 4, psi, dpsi, ddpsi)
    elif form == "wrist_pitch_modes":
        # base-excited along X: M y'' + C y' + K y = -M (X'', 0); the plate l out from joint 3 along the bar, level
        # with its axis: X by u, Z by -l delta, pitched by delta
        M, C, K = wrist_modes_matrices(p)
        Mi = np.linalg.inv(M)
        y, dy, ddy = _modes2(np.ascontiguousarray(-ddX), np.zeros(len(t)), dt, Mi @ K, Mi @ C)
        _add_derivs(out, 0, y[:, 0], dy[:, 0], ddy[:, 0])
        _add_derivs(out, 2, -p["l_m"] * y[:, 1], -p["l_m"] * dy[:, 1], -p["l_m"] * ddy[:, 1])
        _add_derivs(out, 4, y[:, 1], dy[:, 1], ddy[:, 1])
    elif form == "jenkins_mount":
        # the torsional mode of bar and plate through a clamp whose joint micro-slips (a friction-like damping)
        wn = 2 * math.pi * p["f_0_hz"]
        phi, dphi, ddphi, _ = _jenkins_mode(np.ascontiguousarray(-ddth), dt, wn, p["zeta"], p["r"], p["phi_y_rad"])
        _add_derivs(out, 3, phi, dphi, ddphi)
    elif form == "keyed_hub_play":
        # the plate's hub keyed on the bar with a clearance: free within +-gap, the key's torsional stiffness beyond
        wn = 2 * math.pi * p["f_0_hz"]
        phi, dphi, ddphi = _play_mode(np.ascontiguousarray(-ddth), dt, wn, p["zeta"], p["gap_rad"])
        _add_derivs(out, 3, phi, dphi, ddphi)
    elif form == "zener_bushing":
        # the plate on a rubber torsion bushing: a relaxed spring and a Maxwell branch (stiffer the faster it turns)
        w0 = 2 * math.pi * p["f_0_hz"]
        phi, dphi, ddphi = _zener_mode(np.ascontiguousarray(-ddth), dt, w0, w0 * math.sqrt(p["stiffening"] ** 2 - 1.0),
                                       p["tau_s"])
        _add_derivs(out, 3, phi, dphi, ddphi)
    elif form == "grommet_mount":
        # the plate's hub on elastomer grommets: the torsional mode with a rate-independent (structural) loss
        wn = 2 * math.pi * p["f_0_hz"]
        phi, dphi, ddphi = _grommet_mode(np.ascontiguousarray(-ddth), dt, wn, p["eta"], 0.0)
        _add_derivs(out, 3, phi, dphi, ddphi)
    elif form == "seal_drag_torsion":
        # the bar's torsion, its plate end dragged by a seal's (or a bushing's) Coulomb torque on the plate's roll
        wn = 2 * math.pi * p["f_c_hz"]
        c = [np.ascontiguousarray(a) for a in (theta, dth, ddth)]
        phi, dphi, ddphi = _seal_mode(*c, dt, wn, p["zeta"], p["a_f_rad_s2"])
        _add_derivs(out, 3, phi, dphi, ddphi)
    elif form == "hub_end_float":
        # the plate's hub sliding on the bar within its end float, the bore's friction against the plate's weight
        # holding it, the stops (a shoulder, a circlip) taking it back
        u, du, ddu = _end_float(np.ascontiguousarray(-ddX), dt, p["gap_m"], 2 * math.pi * p["f_s_hz"], p["zeta"],
                                p["mu_bore"] * 9.81)
        _add_derivs(out, 0, u, du, ddu)
    elif form == "slack_belt_torsion":
        # the bar rolled through a timing belt whose slack span goes slack beyond phi_s: the stiffness halves
        wn = 2 * math.pi * p["f_0_hz"]
        phi, dphi, ddphi = _belt_mode(np.ascontiguousarray(-ddth), dt, wn, p["zeta"], p["phi_s_rad"], 0.0)
        _add_derivs(out, 3, phi, dphi, ddphi)
    elif form == "coupling_torsion_chain":
        # the motor's elastomer coupling, the bar's hub, the bar's torsion, the plate: two torsional modes in series
        A0, A1 = coupling_chain_matrices(p)
        f = np.ascontiguousarray(-ddth)
        y, dy, ddy = _modes2(f, f, dt, A0, A1)
        _add_derivs(out, 3, y[:, 1], dy[:, 1], ddy[:, 1])
    elif form is not None:
        raise ValueError(f"{form!r} is not a compliance form")
    if raised_m:
        # the top surface's centre at h above the axis: (Y, Z) = h (-sin Theta, cos Theta - 1) from the nominal
        h, th_, dth_, ddth_ = raised_m, out[:, 3], out[:, 8], out[:, 13]
        c, sn = np.cos(th_), np.sin(th_)
        out[:, 1] += -h * sn
        out[:, 6] += -h * c * dth_
        out[:, 11] += -h * (c * ddth_ - sn * dth_ * dth_)
        out[:, 2] += h * (c - 1.0)
        out[:, 7] += -h * sn * dth_
        out[:, 12] += -h * (sn * ddth_ + c * dth_ * dth_)
    if vibration is not None:
        w = 2 * math.pi * vibration["f_hz"]
        a, ph = vibration["accel_m_s2"] / (w * w), vibration["phase"]
        out[:, 2] += a * np.sin(w * t + ph)
        out[:, 7] += a * w * np.cos(w * t + ph)
        out[:, 12] -= a * w * w * np.sin(w * t + ph)
    return out


# ---- sensing --------------------------------------------------------------------------------------------

def tracker_gains(tracking_index: float) -> tuple[float, float]:
    """Steady-state alpha, beta of the constant-velocity Kalman tracker (white-noise acceleration held over a
    frame) for the tracking index Lambda = sigma_a T^2 / sigma_m (Kalata 1984)."""
    L = tracking_index
    r = math.sqrt(L * L + 8 * L)
    return -(L * L + 8 * L - (L + 4) * r) / 8, (L * L + 4 * L - L * r) / 4


@nb.njit(cache=True)
def _alpha_beta(z, T, a, b):
    """Alpha-beta filter of the measurements z (one a frame, T apart), started on the first at rest."""
    out = np.empty_like(z)
    xe, ve = z[0], 0.0
    out[0] = xe
    for k in range(1, len(z)):
        pr = xe + T * ve
        res = z[k] - pr
        xe = pr + a * res
        ve = ve + b / T * res
        out[k] = xe
    return out


@nb.njit(cache=True)
def _ema(z, alpha):
    """Exponential moving average per frame, s_k = alpha z_k + (1 - alpha) s_k-1, started on the first frame."""
    out = np.empty_like(z)
    out[0] = z[0]
    for k in range(1, len(z)):
        out[k] = alpha * z[k] + (1.0 - alpha) * out[k - 1]
    return out


def butterworth_ba(f_c_hz: float, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """The second-order digital Butterworth low-pass at f_c for frames at fps (bilinear, pre-warped at f_c)."""
    return signal.butter(2, f_c_hz, fs=fps)


def butterworth(z: np.ndarray, b: np.ndarray, a: np.ndarray) -> np.ndarray:
    """The pose filtered frame by frame, started at rest on the first frame."""
    return signal.lfilter(b, a, z, zi=signal.lfilter_zi(b, a) * z[0])[0]


def camera_error(p: dict, x: np.ndarray, y: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, ...]:
    """camera_scale_error: the reported positions (about the plate's centre, the frame's origin) scaled by s and
    turned by the angle r about the camera's axis, the yaw offset by r (its rate unchanged)."""
    r = math.radians(p["rotation_deg"])
    c, sn, k = math.cos(r), math.sin(r), p["scale"]
    return k * (c * x - sn * y), k * (sn * x + c * y), yaw + r


def resample_hold(t_ready: np.ndarray, series: tuple, publish_hz: float, t0: float, t1: float) -> tuple:
    """A fixed-rate publisher: at every tick t0 + k / publish_hz (up to t1) the latest pose ready by then (frames ready
    at t_ready), stamped at the tick; ticks before the first frame publish nothing. Returns (stamps, *series)."""
    ticks = np.arange(t0, t1, 1.0 / publish_hz)
    k = np.searchsorted(t_ready, ticks, side="right") - 1
    ok = k >= 0
    return (ticks[ok], *(np.asarray(c)[k[ok]] for c in series))


def running_median(z: np.ndarray, n: int) -> np.ndarray:
    """A causal running median over the last n frames (fewer at the start), frame by frame."""
    return np.array([np.median(z[max(0, k - n + 1):k + 1]) for k in range(len(z))])


def extrapolate(z: np.ndarray, T: float, horizon_s: float) -> np.ndarray:
    """Each frame's value carried horizon_s ahead along the last two frames' slope, z_k + horizon (z_k - z_k-1) / T
    (the first frame as it is)."""
    z = np.asarray(z, dtype=float)
    d = np.zeros_like(z)
    d[1:] = np.diff(z) / T
    return z + horizon_s * d


def ghk_gains(theta: float) -> tuple[float, float, float]:
    """The fading-memory (critically damped) g-h-k filter's gains for the memory factor theta (its triple pole, frame
    to frame; Brookner): g = 1 - theta^3, h = 1.5 (1 - theta)^2 (1 + theta), k = 0.5 (1 - theta)^3 (the acceleration
    updated by 2 k / T^2 of the residual)."""
    return 1 - theta ** 3, 1.5 * (1 - theta) ** 2 * (1 + theta), 0.5 * (1 - theta) ** 3


@nb.njit(cache=True)
def _ghk_predict(z, T, g, h, k, horizon):
    """A constant-acceleration (g-h-k) tracker of the frames z (T apart), started on the first at rest, each
    frame's estimate carried horizon ahead along its velocity and acceleration: x + v L + a L^2 / 2."""
    out = np.empty_like(z)
    xe, ve, ae = z[0], 0.0, 0.0
    out[0] = xe
    for n in range(1, len(z)):
        xp = xe + T * ve + 0.5 * T * T * ae
        vp = ve + T * ae
        r = z[n] - xp
        xe = xp + g * r
        ve = vp + h / T * r
        ae = ae + 2.0 * k / (T * T) * r
        out[n] = xe + horizon * ve + 0.5 * horizon * horizon * ae
    return out


def burst_losses(n: int, loss: float, burst: float, rng: np.random.Generator) -> np.ndarray:
    """Which of n frames are lost (True): a two-state (Gilbert) chain, a lost frame followed by another with
    probability 1 - 1 / burst (bursts of mean length burst), a good one by a lost one with probability q = loss /
    (burst (1 - loss)), so that the fraction lost is loss; the first frame good."""
    q = loss / (burst * (1.0 - loss))
    u = rng.random(n)
    lost = np.zeros(n, bool)
    for k in range(1, n):
        lost[k] = u[k] < (1.0 - 1.0 / burst if lost[k - 1] else q)
    return lost


def hold_lost(series: np.ndarray, lost: np.ndarray) -> np.ndarray:
    """Each lost frame's value replaced by the last good frame's (a tracker that republishes its last pose)."""
    idx = np.where(lost, 0, np.arange(len(lost)))
    return np.asarray(series)[np.maximum.accumulate(idx)]


def stale_transform(t: np.ndarray, P: np.ndarray, z: np.ndarray, plate, lead_s: float) -> np.ndarray:
    """Plate-frame points P (frames, n, 2) at height z (frames,) seen by a world-fixed camera at times t and put
    back into the plate's frame of time t + lead_s: x + X(t) - X(t + d), (y, z) turned by Theta(t) - Theta(t + d)."""
    tp, Xp, Th = plate
    dX = np.interp(t, tp, Xp) - np.interp(t + lead_s, tp, Xp)
    dth = np.interp(t, tp, Th) - np.interp(t + lead_s, tp, Th)
    out = np.empty_like(P)
    out[..., 0] = P[..., 0] + dX[:, None]
    out[..., 1] = P[..., 1] * np.cos(dth)[:, None] - z[:, None] * np.sin(dth)[:, None]
    return out


def interpolated_transform(t: np.ndarray, P: np.ndarray, z: np.ndarray, plate, tf_hz: float,
                           tf_phase: float) -> np.ndarray:
    """Plate-frame points P (frames, n, 2) at height z (frames,) seen by a world-fixed camera at times t and put
    into the plate's frame with the transform interpolated at t between tf samples at tf_hz (from a phase of
    tf_phase of a period): x + X(t) - X_i(t), (y, z) turned by Theta(t) - Theta_i(t), X_i, Theta_i the linear
    interpolation (tf2's, slerp about the bar's fixed axis) of the samples."""
    tp, Xp, Th = plate
    tk = np.arange(tp[0] + tf_phase / tf_hz, tp[-1], 1.0 / tf_hz)
    dX = np.interp(t, tp, Xp) - np.interp(t, tk, np.interp(tk, tp, Xp))
    dth = np.interp(t, tp, Th) - np.interp(t, tk, np.interp(tk, tp, Th))
    out = np.empty_like(P)
    out[..., 0] = P[..., 0] + dX[:, None]
    out[..., 1] = P[..., 1] * np.cos(dth)[:, None] - z[:, None] * np.sin(dth)[:, None]
    return out


def lens_distortion(P: np.ndarray, p: dict) -> np.ndarray:
    """Plate-plane points P (..., 2) as an uncalibrated lens shows them: radially about the principal point c (off
    the plate's centre by centre_m at centre_angle_rad), c + (P - c)(1 + k1 rho^2), rho = |P - c| / height_m the
    normalised image radius of a camera height_m above the plate."""
    c = p["centre_m"] * np.array([math.cos(p["centre_angle_rad"]), math.sin(p["centre_angle_rad"])])
    d = P - c
    rho2 = (d[..., 0] ** 2 + d[..., 1] ** 2) / p["height_m"] ** 2
    return c + d * (1.0 + p["k1"] * rho2)[..., None]


def camera_in_plate(t: np.ndarray, plate, offset_xy, height_m: float) -> np.ndarray:
    """A world-fixed camera, height_m above the plate's resting centre and offset_xy (m) off it, in the plate's frame
    at times t (frames, 3): R_x(Theta)^T ((dx, dy, H) - (X, 0, 0)) for the plate at X along the bar, rolled Theta."""
    tp, Xp, Th = plate
    X, th = np.interp(t, tp, Xp), np.interp(t, tp, Th)
    dx, dy = offset_xy
    c, s_ = np.cos(th), np.sin(th)
    return np.column_stack([dx - X, c * dy + s_ * height_m, -s_ * dy + c * height_m])


GLARE_SUB = 10   # sub-samples per tile side of specular_glare_pose's mask


def glare_centroid(P: np.ndarray, yaw: np.ndarray, tile_m: float, foot: np.ndarray,
                   radius: np.ndarray) -> np.ndarray:
    """The centroid (frames, 2) of the tiles' area P (frames, n, 2 centres; tiles tile_m square, turned by yaw) outside
    the glare disc of the given radius about foot (frames, 2): each tile sampled on GLARE_SUB x GLARE_SUB points."""
    g = ((np.arange(GLARE_SUB) + 0.5) / GLARE_SUB - 0.5) * tile_m
    gx, gy = (a.ravel() for a in np.meshgrid(g, g))
    c, s_ = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    ox, oy = c * gx - s_ * gy, s_ * gx + c * gy                      # (frames, k)
    sx = P[:, :, None, 0] + ox[:, None, :]
    sy = P[:, :, None, 1] + oy[:, None, :]
    vis = (sx - foot[:, 0, None, None]) ** 2 + (sy - foot[:, 1, None, None]) ** 2 >= radius[:, None, None] ** 2
    n = np.maximum(vis.sum(axis=(1, 2)), 1)
    return np.column_stack([(sx * vis).sum(axis=(1, 2)) / n, (sy * vis).sum(axis=(1, 2)) / n])


def plane_parallax(P3: np.ndarray, cam: np.ndarray, z_a: float = 0.0) -> np.ndarray:
    """Plate-frame points P3 (frames, n, 3) seen from the camera cam (frames, 3, plate frame) and put on the plane z =
    z_a along their viewing rays (a plate-plane homography, corrected to an assumed height z_a, applied to points at
    another height)."""
    cz = cam[:, None, 2]
    k = (cz - z_a) / (cz - P3[..., 2])
    return cam[:, None, :2] + (P3[..., :2] - cam[:, None, :2]) * k[..., None]


def tag_weights(layout: np.ndarray, tile_m: float, centre, side_m: float) -> np.ndarray:
    """The share of a square tag of side side_m centred at centre (layout frame, its sides along the layout's axes)
    lying on each tile (tile_m squares at layout): the overlap areas, normalised."""
    lo = np.maximum(layout - 0.5 * tile_m, np.asarray(centre) - 0.5 * side_m)
    hi = np.minimum(layout + 0.5 * tile_m, np.asarray(centre) + 0.5 * side_m)
    a = np.prod(np.clip(hi - lo, 0.0, None), axis=1)
    return a / a.sum()


def weighted_fit(ref: np.ndarray, P: np.ndarray, wts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weighted least-squares 2-D rigid fit of ref (n, 2) onto P (frames, n, 2): P ~ R(yaw) ref + (tx, ty), weights
    wts (n,) summing to 1; yaw unwrapped."""
    cs = wts @ ref
    cd = np.einsum("n,fnk->fk", wts, P)
    a = ref - cs
    b = P - cd[:, None, :]
    sn = np.einsum("n,fn->f", wts, a[:, 0] * b[..., 1] - a[:, 1] * b[..., 0])
    cn = np.einsum("n,fn->f", wts, a[:, 0] * b[..., 0] + a[:, 1] * b[..., 1])
    yaw = np.unwrap(np.arctan2(sn, cn))
    c, s_ = np.cos(yaw), np.sin(yaw)
    return cd[:, 0] - (c * cs[0] - s_ * cs[1]), cd[:, 1] - (s_ * cs[0] + c * cs[1]), yaw


def tag_pose(P: np.ndarray, layout: np.ndarray, p: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """offset_tag_pose: the pose a tag stuck on the sheet reports for tile centres P (frames, n, 2): the tag's
    centre (offset_m from the layout's centre at offset_angle_rad) where the tiles under it carry it (their rigid
    fit weighted by the tag's area on each), its yaw turned by turn_deg."""
    tile_m = float(np.min(np.linalg.norm(layout[1:] - layout[0], axis=1)))
    c0 = layout.mean(axis=0)
    tag = c0 + p["offset_m"] * np.array([math.cos(p["offset_angle_rad"]), math.sin(p["offset_angle_rad"])])
    tx, ty, yaw = weighted_fit(layout, P, tag_weights(layout, tile_m, tag, p["tag_m"]))
    # the pose the pipeline reports: the tag's centre and axes, taken for the sheet's centre and axes
    d = tag - c0
    c, s_ = np.cos(yaw), np.sin(yaw)
    x0, y0 = tx + c * c0[0] - s_ * c0[1], ty + s_ * c0[0] + c * c0[1]
    return x0 + c * d[0] - s_ * d[1], y0 + s_ * d[0] + c * d[1], yaw + math.radians(p["turn_deg"])


def tracked_between(z: np.ndarray, detected: np.ndarray, gain: float) -> np.ndarray:
    """detect_track_pose: the detections z at the frames detected (the first frame one too), in between the last
    detection plus the tracker's frame increments, each gain x the true one: z_d + gain (z - z_d)."""
    idx = np.where(detected, np.arange(len(z)), 0)
    last = np.maximum.accumulate(idx)
    z = np.asarray(z, dtype=float)
    return z[last] + gain * (z - z[last])


def mount_sway(t: np.ndarray, plate, p: dict) -> np.ndarray:
    """camera_mount_sway: the camera's sway along the bar (m) at times t, its mount's mode base-excited by the
    table's recoil from the plate's motion: u'' + 2 zeta w_m u' + w_m^2 u = kappa X'' (on the plate's grid)."""
    tp, Xp, _ = plate
    dtp = float(tp[1] - tp[0])
    ddX = np.gradient(np.gradient(Xp, dtp), dtp)
    u, _, _ = _mode(np.ascontiguousarray(p["kappa"] * ddX), dtp, 2 * math.pi * p["f_m_hz"], p["zeta"])
    return np.interp(t, tp, u)


def oblique_map(p: dict) -> np.ndarray:
    """oblique_view_pose: the 2 x 2 map of the plate's plane (about its centre) a camera tilted tilt_deg towards
    azimuth_rad shows, under weak perspective, to a pipeline that takes it for a view straight down: foreshortened by
    cos(tilt) along the azimuth, unchanged across it."""
    a, c = p["azimuth_rad"], math.cos(math.radians(p["tilt_deg"]))
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return R @ np.diag([c, 1.0]) @ R.T


def coarse_stamps(t: np.ndarray, tick_s: float, phase: float) -> np.ndarray:
    """The times t as a clock of resolution tick_s reads them (its ticks at (k + phase) tick_s): the last tick."""
    return (np.floor(t / tick_s - phase) + phase) * tick_s


def observe(form: str | None, p: dict | None, rec_t: np.ndarray, tiles: np.ndarray, layout: np.ndarray,
            t_from: float, t_to: float, rng: np.random.Generator, pose_fn, plate=None) -> tuple[np.ndarray, ...]:
    """Vision observations of the object between t_from and t_to: (stamps, x, y, yaw), noise-free.

    Base camera (form None): 60 fps at a random phase, stamped at exposure. pose_fn(layout, tiles) -> x, y, yaw
    is the rigid fit of the layout to (..., n, 2) tile centres. plate (t, X, Theta) on rec_t's clock: the plate's
    pose (stale_transform_pose re-expresses the world-fixed camera's view in a plate frame of another time)."""
    fps = p["fps"] if form in ("frame_latency", "motion_blur", "kalman_tracker", "ema_smoother",
                               "butterworth_pose", "resampled_pose", "median_pose", "extrapolated_pose",
                               "ghk_predictor", "held_pose_dropouts", "stale_transform_pose",
                               "interpolated_tf_pose", "lens_distortion_pose", "specular_glare_pose",
                               "plane_parallax_pose", "offset_tag_pose", "coarse_clock_pose", "frame_counter_pose",
                               "detect_track_pose", "camera_mount_sway", "oblique_view_pose") else 60.0
    # the camera's true frame rate (frame_counter_pose's is off its nominal one)
    rate = fps * (1.0 + p["rate_error"]) if form == "frame_counter_pose" else fps
    t_exp = np.arange(t_from, t_to, 1.0 / rate) + rng.uniform(0, 1.0 / rate)
    t_exp = t_exp[t_exp <= rec_t[-1]]
    if form == "frame_drops":
        t_exp = t_exp[rng.random(len(t_exp)) >= p["drop_p"]]

    def tiles_at(tq):  # tile centres (len(tq), n, 2) at times tq (scalar per frame or (frames, n))
        tq = np.clip(tq, rec_t[0], rec_t[-1])
        k = np.clip(np.searchsorted(rec_t, tq) - 1, 0, len(rec_t) - 2)
        a = ((tq - rec_t[k]) / (rec_t[k + 1] - rec_t[k]))[..., None]
        if tq.ndim == 1:
            return tiles[k, :, :2] * (1 - a[..., None]) + tiles[k + 1, :, :2] * a[..., None]
        n = tiles.shape[1]
        idx = np.arange(n)[None, :]
        return tiles[k, idx, :2] * (1 - a) + tiles[k + 1, idx, :2] * a

    if form == "rolling_shutter":
        # each tile at its image row's read time; rows along the plate's y (at the frame's mean pose)
        P0 = tiles_at(t_exp)
        yrel = (P0[..., 1] - P0[..., 1].min(axis=1, keepdims=True))
        span = np.maximum(P0[..., 1].max(axis=1, keepdims=True) - P0[..., 1].min(axis=1, keepdims=True), 1e-6)
        tq = t_exp[:, None] + p["readout_s"] * yrel / span
        x, y, yaw = pose_fn(layout, tiles_at(tq))
        stamps = t_exp + p["latency_s"]
    elif form == "motion_blur":
        # the image integrates the exposure: the tiles' mean position over it (9 sub-samples)
        sub = np.linspace(0.0, p["exposure_s"], 9)
        P = np.mean([tiles_at(t_exp + s) for s in sub], axis=0)
        x, y, yaw = pose_fn(layout, P)
        stamps = t_exp + p["latency_s"]
    elif form == "stale_transform_pose":
        # a world-fixed camera; the node puts each exposure's view into the plate's frame with the newest transform
        # it has when done, lead_s after the exposure: p_est = T(t + d)^-1 T(t) p, T = (X along x, Theta about x)
        P3 = stale_transform(t_exp, tiles_at(t_exp), np.interp(t_exp, rec_t, tiles[:, :, 2].mean(axis=1)), plate,
                             p["lead_s"])
        x, y, yaw = pose_fn(layout, P3)
        stamps = t_exp.copy()
    elif form == "interpolated_tf_pose":
        # a world-fixed camera; the node looks the plate's transform up at the exposure's stamp, which tf2
        # interpolates between the joint states' transforms published at tf_hz
        P3 = interpolated_transform(t_exp, tiles_at(t_exp), np.interp(t_exp, rec_t, tiles[:, :, 2].mean(axis=1)),
                                    plate, p["tf_hz"], p["tf_phase"])
        x, y, yaw = pose_fn(layout, P3)
        stamps = t_exp.copy()
    elif form == "lens_distortion_pose":
        # the tiles through the lens' radial (barrel) distortion, fitted as if it were calibrated out
        x, y, yaw = pose_fn(layout, lens_distortion(tiles_at(t_exp), p))
        stamps = t_exp.copy()
    elif form == "specular_glare_pose":
        # a co-axial light's highlight on the glossy sheet about the point of the plate's plane nearest the camera
        # (where the surface faces it): those pixels saturate and drop out of the object's mask, whose centroid is
        # the position; the yaw (the tiles' edges, the mark) unaffected
        P = tiles_at(t_exp)
        _, _, yaw = pose_fn(layout, P)
        cam = camera_in_plate(t_exp, plate, p["offset_m"], p["height_m"])
        tile_m = float(np.min(np.linalg.norm(layout[1:] - layout[0], axis=1)))
        cen = glare_centroid(P, yaw, tile_m, cam[:, :2], cam[:, 2] * math.tan(math.radians(p["lobe_deg"])))
        cs = layout.mean(axis=0)
        x = cen[:, 0] - (np.cos(yaw) * cs[0] - np.sin(yaw) * cs[1])
        y = cen[:, 1] - (np.sin(yaw) * cs[0] + np.cos(yaw) * cs[1])
        stamps = t_exp.copy()
    elif form == "plane_parallax_pose":
        # a world-fixed camera, the object's image put into the plate's frame through the plate plane's homography:
        # its top face (the tiles' centres raised by their resting height) seen displaced along the viewing rays
        P = tiles_at(t_exp)
        z = np.column_stack([np.interp(t_exp, rec_t, tiles[:, i, 2]) for i in range(tiles.shape[1])])
        z = z + float(np.median(tiles[0, :, 2]))
        off = (p["offset_m"] * math.cos(p["offset_angle_rad"]), p["offset_m"] * math.sin(p["offset_angle_rad"]))
        cam = camera_in_plate(t_exp, plate, off, p["height_m"])
        x, y, yaw = pose_fn(layout, plane_parallax(np.concatenate([P, z[..., None]], axis=-1), cam, p["assumed_m"]))
        stamps = t_exp.copy()
    elif form == "oblique_view_pose":
        # the plate's plane through the tilted camera's foreshortening, fitted as if seen straight down
        x, y, yaw = pose_fn(layout, tiles_at(t_exp) @ oblique_map(p).T)
        stamps = t_exp.copy()
    elif form == "offset_tag_pose":
        # a fiducial tag stuck on the sheet by hand, off its centre and turned: the tag's pose reported as the sheet's
        x, y, yaw = tag_pose(tiles_at(t_exp), layout, p)
        stamps = t_exp.copy()
    else:
        x, y, yaw = pose_fn(layout, tiles_at(t_exp))
        stamps = t_exp.copy()
        if form == "camera_mount_sway":
            # the camera swaying along the bar on its mount: the scene seen shifted against it
            x = x - mount_sway(t_exp, plate, p)
        elif form == "frame_counter_pose":
            # stamped from the frame's index at the nominal rate, counted from the first frame's arrival
            stamps = t_exp[0] + p["latency_s"] + np.arange(len(t_exp)) / fps
        elif form == "detect_track_pose":
            # the detector every n-th frame, in between a frame-to-frame tracker that sees each increment gain x
            nd = max(1, int(round(fps / p["detect_hz"])))
            k = np.arange(len(t_exp))
            det = ((k + int(p["detect_phase"] * nd)) % nd == 0) | (k == 0)
            x, y, yaw = (tracked_between(c, det, p["flow_gain"]) for c in (x, y, np.unwrap(yaw)))
        elif form == "coarse_clock_pose":
            # stamped on arrival (latency_s after the exposure) by a clock that reads in ticks of tick_s
            stamps = coarse_stamps(t_exp + p["latency_s"], p["tick_s"], p["tick_phase"])
        elif form == "frame_latency":
            stamps = t_exp + p["latency_s"] + np.maximum(rng.normal(0, p["jitter_sd_s"], len(t_exp)),
                                                         -0.5 * p["latency_s"])
            o = np.argsort(stamps)
            stamps, x, y, yaw = stamps[o], x[o], y[o], yaw[o]
        elif form == "frame_drops":
            stamps = t_exp + p["latency_s"] + rng.exponential(p["transport_mean_s"], len(t_exp))
            o = np.argsort(stamps)
            stamps, x, y, yaw = stamps[o], x[o], y[o], yaw[o]
        elif form == "kalman_tracker":
            a, b = tracker_gains(p["tracking_index"])
            T = 1.0 / fps
            x, y, yaw = (_alpha_beta(np.ascontiguousarray(c, dtype=float), T, a, b) for c in (x, y, np.unwrap(yaw)))
        elif form == "ema_smoother":
            x, y, yaw = (_ema(np.ascontiguousarray(c, dtype=float), p["alpha"]) for c in (x, y, np.unwrap(yaw)))
            stamps = t_exp + p["latency_s"]
        elif form == "butterworth_pose":
            b, a = butterworth_ba(p["f_c_hz"], fps)
            x, y, yaw = (butterworth(np.ascontiguousarray(c, dtype=float), b, a) for c in (x, y, np.unwrap(yaw)))
            stamps = t_exp + p["latency_s"]
        elif form == "median_pose":
            x, y, yaw = (running_median(np.asarray(c, dtype=float), p["window"]) for c in (x, y, np.unwrap(yaw)))
            stamps = t_exp + p["latency_s"]
        elif form == "extrapolated_pose":
            # latency compensation: the pose predicted to the publish time along the last two frames' slope
            x, y, yaw = (extrapolate(c, 1.0 / fps, p["latency_s"]) for c in (x, y, np.unwrap(yaw)))
            stamps = t_exp + p["latency_s"]
        elif form == "ghk_predictor":
            # a constant-acceleration tracker predicting each frame's pose to its publish time
            gk = ghk_gains(p["theta"])
            x, y, yaw = (_ghk_predict(np.ascontiguousarray(c, dtype=float), 1.0 / fps, *gk, p["latency_s"])
                         for c in (x, y, np.unwrap(yaw)))
            stamps = t_exp + p["latency_s"]
        elif form == "held_pose_dropouts":
            # frames lost in bursts (the marker occluded or washed out): the node republishes the last good pose
            # with each frame's own stamp
            lost = burst_losses(len(t_exp), p["loss"], p["burst"], rng)
            x, y, yaw = (hold_lost(c, lost) for c in (x, y, np.unwrap(yaw)))
            stamps = t_exp + p["latency_s"]
        elif form == "resampled_pose":
            stamps, x, y, yaw = resample_hold(t_exp + p["latency_s"], (x, y, np.unwrap(yaw)), p["publish_hz"],
                                              t_from + rng.uniform(0, 1.0 / p["publish_hz"]), t_to)
        elif form is not None:
            raise ValueError(f"{form!r} is not a sensing form")
    return stamps, x, y, np.unwrap(yaw)
