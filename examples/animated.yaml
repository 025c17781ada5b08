# Keyframe animation: a box turning on a turntable, a ball bouncing, a light dimming, over four
# seconds, looped.  durer render examples/animated.yaml  (the scene at t = 0), or step it with
# Scene.advance(t) / Scene.frames(n, fps).
# Right-handed, +Y up, metres; angles in degrees (see docs/scene-format.md).
name: animated
camera: main
render: {width: 640, height: 480, background: [0.05, 0.05, 0.07]}

materials:
  floor: {color: [0.6, 0.6, 0.65], checker_scale: 2, checker_color: [0.3, 0.3, 0.33], ks: 0.05}
  box: {color: "#3a6ea5", ks: 0.5, shininess: 40}
  ball: {color: "#e0552b", ks: 0.7, shininess: 90, specular: blinn}

nodes:
  - type: transform
    translation: [0, 3, 7]
    look_at: [0, 0.8, 0]
    children:
      - {type: camera, name: main, fov_y_deg: 40}
  - {type: light, kind: ambient, intensity: 0.25}
  - {type: light, name: key, kind: spot, position: [2, 6, 3], direction: [-2, -6, -3],
     cutoff_deg: 35, exponent: 4, intensity: 1.0}
  - {type: shape, geometry: plane, extent: 20, material: floor}

  - type: transform
    name: turntable
    translation: [-1.2, 0.5, 0]
    children:
      - type: transform
        scale: 0.5
        children:
          - {type: shape, geometry: box, material: box}

  - type: transform
    name: ball
    translation: [1.3, 0.5, 0]
    scale: 0.5
    children:
      - {type: shape, geometry: sphere, material: ball}

animations:
  - name: loop
    tracks:
      - target: turntable
        property: euler_deg
        times: [0, 2, 4]
        values: [[0, 0, 0], [0, 180, 0], [0, 360, 0]]
        after: loop
      - target: ball
        property: translation
        times: [0, 0.5, 1, 1.5, 2]
        values: [[1.3, 0.5, 0], [1.3, 2.0, 0], [1.3, 0.5, 0], [1.3, 2.0, 0], [1.3, 0.5, 0]]
        interpolation: catmull-rom
        after: loop
      - target: key
        property: intensity
        times: [0, 2, 4]
        values: [1.0, 0.3, 1.0]
        after: loop
