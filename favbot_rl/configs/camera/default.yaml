# FAVbot camera and star-target scene (favbot_rl.camera.CameraConfig).
# Lengths in cm, angles in degrees, grey levels as fractions of full scale (1.0 = 255).

# --- static (shape) settings: changing them recompiles
rows: 30                # paper: images down-sampled to 30 x 40
cols: 40
supersample: 1          # k x k coverage samples per pixel; 1 = analytic edge coverage only
mode: upright           # upright: star printed on a standing card; floor: star lying on the floor
star: pentagram         # pentagram: regular star, fastest; general: any star_inner_ratio

# --- camera geometry
height_cm: 3.0          # lens above the floor; body is 4.5 cm tall incl. 1.2-cm bristles
pitch_deg: 0.0          # positive = looking down; the paper gives no tilt
hfov_deg: 60.0          # paper: 60 deg field of view (vertical follows: 46.8 deg at 4:3)
cam_offset_cm: 1.5      # camera at the body front = body radius ahead of the centre

# --- target
star_outer_cm: 2.5      # tip radius: a 5-cm star, a size that fits a hand-held card
star_inner_ratio: 0.381966  # inner/outer radius of the regular star; other values need star: general
star_height_cm: 3.0     # upright: star centre at camera height, card resting on the floor
card_half_width_cm: 3.0 # 6 x 6 cm white card
card_half_height_cm: 3.0

# --- photometry (randomise these per episode for robustness)
floor_level: 0.35       # glass table over a darker surface
background_level: 0.6   # lab background above the horizon
card_level: 0.9         # white card
star_level: 0.1         # black printed star
brightness: 0.0         # added to every level
contrast: 1.0           # levels scaled about mid-grey
noise_std: 0.02         # sensor noise, ~5 grey levels
