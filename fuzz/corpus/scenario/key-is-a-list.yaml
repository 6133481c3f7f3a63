name: x
[a, b]: 1
controller:
  {kind: anpc}: 1
