# Simulated / real camera (peel_ros.core.vision.camera.CameraConfig). World-fixed, looking straight
# down on the plate (nominal centre (0.95, 0, 0.30)); image +x = world +x, image up = world +y.
# The 100 mm plate spans ~65 % of the image height. Intrinsics from fov_y_deg unless fx/fy/cx/cy given.
position_m: [0.95, 0.0, 0.51]
look_at_m: [0.95, 0.0, 0.30]
up: [0.0, 1.0, 0.0]
width: 640
height: 480
fov_y_deg: 40.0
fx: null
fy: null
cx: null
cy: null
rate_hz: 60.0
near_m: 0.02
far_m: 3.0
frame_id: camera_optical
