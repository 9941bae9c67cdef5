"""ROS-free core, one package per part: ``physics`` (the paper's sheet model and its numerics), ``arm``
(kinematics, trajectories, the trajectory controller), ``studies`` (sweeps, optimum motion, figures),
``estimation`` (an object's parameters from tests), ``vision`` (pose and omega_B from camera frames), ``gap``
(sim-to-real gap diagnosis), ``reality`` (the gap validation's independent reality), ``recording`` (bag repair)."""
