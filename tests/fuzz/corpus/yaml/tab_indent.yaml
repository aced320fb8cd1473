description:
	b: 1
