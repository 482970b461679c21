# One attempt of the solve ladder, in the order tried.
string kind
string status
int32 iterations
float64 ms
int32 evaluation_errors  # trial points at which a safety row could not be evaluated
