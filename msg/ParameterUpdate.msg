# Parameter store changed: published after every set, reset and load.
# Modules poll it (at most once a second is enough) and refresh their typed handles.
uint64 timestamp	# time since boot (us)
uint32 instance		# counts up by one per change of the store
uint32 get_count	# number of parameter reads since boot
uint32 set_count	# number of parameter writes since boot
uint32 changed		# parameters whose value differs from the default
bool custom_default	# an airframe set at least one default
