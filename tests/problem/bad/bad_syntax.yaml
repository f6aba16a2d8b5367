name: broken
tasks:
  - name: a
    object: [board
