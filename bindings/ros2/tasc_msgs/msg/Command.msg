# /<ns>/command (DDS rt/<ns>/command): read only when the run enables it (tasc run --dds-commands).
# Reliable, volatile. Either list may be empty; a command is applied whole at one cycle boundary
# or not at all, and gets exactly one CommandReply on /<ns>/command_reply. docs/dds.md.

uint8 MODE_RUN=1
uint8 MODE_HOLD=2
uint8 MODE_STOP=3

string client                   # who asks (echoed in the reply)
uint64 id                       # echoed in the reply
uint8 mode                      # 0: unchanged, else MODE_*
NamedValue[] references         # output name -> y_d target
NamedValue[] reference_rates    # output name -> max |ydot_d| (inf: step)
NamedValue[] gains              # output name -> K_p
NamedValue[] weights            # output name -> W_y, 0 switches the constraint off
NamedValue[] parameters         # tunable parameter name -> value
