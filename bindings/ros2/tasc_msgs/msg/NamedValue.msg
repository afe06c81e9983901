# A name and a value (Command's fields).
string name
float64 value
