"""The paper's physics (no rclpy, no PyBullet): ``params`` (object, plate motion and numerics, the paper's values
as defaults), ``layout`` (the tiles and the vision mark), ``sheet_kernel`` (the compiled 52-tile integrator,
eqs. 1-2 and 10-11), ``sheet`` (the simulator around it), ``simulation`` (one run and what it measures, section
VI), ``modal`` and ``omega_n`` (the first bending frequency, section VI-A)."""
