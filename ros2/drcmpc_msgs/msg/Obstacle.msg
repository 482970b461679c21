# An obstacle as observed now.
string id
State state
