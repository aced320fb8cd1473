? [complex, key]
: value
{a: 1}: 2
