description: [1, 2
