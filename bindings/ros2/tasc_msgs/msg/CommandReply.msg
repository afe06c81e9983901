# /<ns>/command_reply (DDS rt/<ns>/command_reply): exactly one per command. Reliable, volatile.
string client
uint64 id
bool accepted
string reason          # why rejected, "" when accepted
uint64 applied_cycle   # the cycle boundary it took effect at
