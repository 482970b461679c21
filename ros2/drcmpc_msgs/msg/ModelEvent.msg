# Topic /drcmpc/model_events (transient local: a late subscriber gets the active model).
string event       # activated
string name
int32 version
int32 previous_version  # 0 when there was none
string time        # ISO-8601 UTC
