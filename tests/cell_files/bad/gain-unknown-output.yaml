task: rosta
gains:
  a.force_z: 3
  a.forse_z: 2
