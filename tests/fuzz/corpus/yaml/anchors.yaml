description: &x {b: 1}
description: *x
<<: *x
