# bad model: the top level is a list, not a mapping
- name: base
- planar: true
