# Levels of detail: a row of spheres walking away from the camera, each an LOD of three
# icospheres; far ones draw the coarse level.  durer render examples/lod.yaml
# Right-handed, +Y up, metres; angles in degrees (see docs/scene-format.md).
name: lod
camera: main
render: {width: 800, height: 450, background: [0.03, 0.03, 0.05]}

materials:
  fine: {color: [0.2, 0.7, 0.3], ks: 0.4, shininess: 48, shading: flat}
  middle: {color: [0.9, 0.7, 0.2], ks: 0.4, shininess: 48, shading: flat}
  coarse: {color: [0.8, 0.2, 0.2], ks: 0.4, shininess: 48, shading: flat}
  ground: {color: [0.7, 0.7, 0.7], checker_scale: 1, checker_color: [0.35, 0.35, 0.35], ks: 0.0}

meshes:          # each mesh is made once and shared by every sphere that uses it
  fine: {type: icosphere, subdivisions: 4}
  middle: {type: icosphere, subdivisions: 2}
  coarse: {type: icosphere, subdivisions: 0}

nodes:
  - type: transform
    translation: [5, 2.5, 6]
    look_at: [0, 1, -11]
    children:
      - {type: camera, name: main, fov_y_deg: 45, near: 0.1, far: 200}
  - {type: light, kind: ambient, intensity: 0.3}
  - {type: light, name: sun, kind: directional, direction: [-0.4, -1, -0.5], intensity: 0.9}
  - {type: shape, geometry: plane, extent: 60, material: ground}

  - &ball           # a YAML anchor: the same mapping is reused below, moved each time
    type: transform
    translation: [0, 1, 0]
    children:
      - type: lod
        ranges: [8, 18]            # metres from the eye: fine below 8, middle to 18, coarse beyond
        children:
          - {type: shape, mesh: fine, material: fine}
          - {type: shape, mesh: middle, material: middle}
          - {type: shape, mesh: coarse, material: coarse}
  - {<<: *ball, translation: [0, 1, -5]}
  - {<<: *ball, translation: [0, 1, -10]}
  - {<<: *ball, translation: [0, 1, -15]}
  - {<<: *ball, translation: [0, 1, -20]}
  - {<<: *ball, translation: [0, 1, -25]}
