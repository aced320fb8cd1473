description: "\x00\u00e9\U0001F600\t"
description: |
  block
  text
description: >-
  folded
