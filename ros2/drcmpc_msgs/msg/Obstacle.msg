# An obstacle as observed now.
string id
State state
string obstacle_class  # JSON "class": "" for the configuration's default class
