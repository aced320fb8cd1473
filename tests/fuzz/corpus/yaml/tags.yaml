!!str description: !custom 3
