# The object set of the twin. Data, not code: add or change objects here.
# size_mm: prism = [length, width, height]; cylinder = [length, diameter] (it lies on its side);
# sphere = [diameter]. Long edges lie along the object's own x axis.
# set: train objects are used for training and test; untrained objects only for generalisation tests.
shape_classes:          # shape label values of the paper
  prism: 0.2
  cylinder: 0.35
  large_sphere: 0.5
  medium_sphere: 0.65
  small_sphere: 0.8
objects:
  # --- 9 training objects: 5 shape classes, various sizes and masses ---
  - {id: prism_wood,       set: train, shape: prism,         geometry: box,      size_mm: [60, 30, 20], mass_g: 25,  friction: 0.25}
  - {id: prism_heavy,      set: train, shape: prism,         geometry: box,      size_mm: [50, 25, 25], mass_g: 180, friction: 0.20}
  - {id: cylinder_wood,    set: train, shape: cylinder,      geometry: cylinder, size_mm: [60, 25],     mass_g: 20,  friction: 0.45}
  - {id: cylinder_heavy,   set: train, shape: cylinder,      geometry: cylinder, size_mm: [45, 30],     mass_g: 150, friction: 0.35}
  - {id: sphere_large,     set: train, shape: large_sphere,  geometry: sphere,   size_mm: [50],         mass_g: 60,  friction: 0.40}
  - {id: sphere_large_hv,  set: train, shape: large_sphere,  geometry: sphere,   size_mm: [48],         mass_g: 200, friction: 0.35}
  - {id: sphere_medium,    set: train, shape: medium_sphere, geometry: sphere,   size_mm: [36],         mass_g: 45,  friction: 0.40}
  - {id: sphere_medium_hv, set: train, shape: medium_sphere, geometry: sphere,   size_mm: [35],         mass_g: 120, friction: 0.35}
  - {id: sphere_small,     set: train, shape: small_sphere,  geometry: sphere,   size_mm: [22],         mass_g: 40,  friction: 0.40}
  # --- 8 untrained objects: other sizes, masses, aspect ratios and friction ---
  - {id: u_prism_long,     set: untrained, shape: prism,         geometry: box,      size_mm: [75, 20, 15], mass_g: 30,  friction: 0.35}
  - {id: u_prism_squat,    set: untrained, shape: prism,         geometry: box,      size_mm: [40, 30, 30], mass_g: 90,  friction: 0.15}
  - {id: u_cylinder_thin,  set: untrained, shape: cylinder,      geometry: cylinder, size_mm: [70, 16],     mass_g: 35,  friction: 0.30}
  - {id: u_cylinder_fat,   set: untrained, shape: cylinder,      geometry: cylinder, size_mm: [40, 36],     mass_g: 100, friction: 0.55}
  - {id: u_sphere_large,   set: untrained, shape: large_sphere,  geometry: sphere,   size_mm: [55],         mass_g: 30,  friction: 0.60}
  - {id: u_sphere_medium,  set: untrained, shape: medium_sphere, geometry: sphere,   size_mm: [40],         mass_g: 170, friction: 0.25}
  - {id: u_sphere_small,   set: untrained, shape: small_sphere,  geometry: sphere,   size_mm: [26],         mass_g: 70,  friction: 0.30}
  - {id: u_sphere_tiny,    set: untrained, shape: small_sphere,  geometry: sphere,   size_mm: [18],         mass_g: 25,  friction: 0.50}
