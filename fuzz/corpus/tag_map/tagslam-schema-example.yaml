bodies:
  - rig:
      is_static: true
      default_tag_size: 0.2
      pose:
        position: {x: 1, y: 0, z: 0}
        rotation: {x: 0, y: 0, z: 1.5707963}
      tags:
        - id: 7
          pose:
            position: {x: 0, y: 0, z: 0}
            rotation: {x: 0, y: 0, z: 0}
