# durer's showcase scene, the one `durer render` draws when given no file (this is a copy of
# src/durer/data/showcase.yaml). Right-handed, +Y up, metres; colours linear RGB; degrees.
name: showcase
camera: main
render: {width: 800, height: 600, background: [0.02, 0.02, 0.03]}

materials:
  floor: {color: [1.0, 1.0, 1.0], texture: textures/checker.png, filter: trilinear,
          ka: 0.35, kd: 0.75, ks: 0.08, shininess: 16}
  glossy_red: {color: [0.75, 0.06, 0.05], ka: 0.2, kd: 0.75, ks: 0.6, shininess: 80}
  bricks: {color: [1.0, 1.0, 1.0], texture: textures/bricks.png, ka: 0.3, kd: 0.8, ks: 0.05, shininess: 8}
  gold: {color: [0.85, 0.6, 0.15], ka: 0.2, kd: 0.6, ks: 0.7, shininess: 48,
         specular: blinn, specular_color: [1.0, 0.85, 0.5]}
  blue: {color: [0.12, 0.3, 0.8], ka: 0.2, kd: 0.8, ks: 0.4, shininess: 24, shading: gouraud}
  glass: {color: [0.55, 0.85, 0.75], ka: 0.2, kd: 0.5, ks: 0.8, shininess: 96, opacity: 0.45}

meshes:
  tiles: {type: grid, width: 16, depth: 16, uv_scale: 4}

nodes:
  - type: transform
    translation: [0.4, 3.4, 7.6]
    look_at: [0.0, 0.55, 0.0]
    children:
      - {type: camera, name: main, fov_y_deg: 38, near: 0.1, far: 60}

  - {type: light, name: ambient, kind: ambient, intensity: 0.35}
  - {type: light, name: sun, kind: directional, direction: [-0.5, -1.0, -0.6],
     color: [1.0, 0.95, 0.85], intensity: 0.8}
  - {type: light, name: fill, kind: point, position: [3.5, 3.0, 3.5], color: [0.55, 0.65, 1.0],
     intensity: 1.2, attenuation: [1.0, 0.05, 0.02]}
  - {type: light, name: spot, kind: spot, position: [-1.75, 4.5, 0.2], direction: [0, -1, 0],
     cutoff_deg: 25, exponent: 6, intensity: 0.6}

  - {type: shape, name: floor, mesh: tiles, material: floor}

  - type: transform
    name: sphere
    translation: [-1.75, 0.85, 0.2]
    scale: 0.85
    children:
      - {type: shape, geometry: sphere, material: glossy_red}

  - type: transform
    name: box
    translation: [0.15, 0.65, -1.6]
    euler_deg: [0, 28, 0]
    scale: 0.65
    children:
      - {type: shape, geometry: box, material: bricks}

  - type: transform
    name: torus
    translation: [1.75, 0.84, 0.1]
    euler_deg: [90, -35, 0]
    order: xyz         # lower case: extrinsic, about x first, then about the fixed y axis
    children:
      - type: shape
        geometry: {type: torus, major_radius: 0.62, minor_radius: 0.22,
                   major_segments: 64, minor_segments: 24}
        material: gold

  - type: transform
    name: cone
    translation: [0.25, 0.6, 1.5]   # the cone is centred: its base stands on the floor
    children:
      - {type: shape, geometry: {type: cone, radius: 0.5, height: 1.2, segments: 48}, material: blue}

  - type: transform
    name: glass
    translation: [-0.55, 0.8, 2.2]
    children:
      - type: shape
        geometry: {type: cylinder, radius: 0.35, height: 1.6, segments: 48}
        material: glass
