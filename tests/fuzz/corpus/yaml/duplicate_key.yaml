description: 1
description: 2
