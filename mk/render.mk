# The render stage (docs/render.md): the group run's snapshot strip (fig. 6), movie and poster,
# drawn from its run file; re-rendering never re-runs. Outputs appear only when complete.
GROUP_DIR := $(OUT)/table1_group

$(GROUP_DIR)/strip.png: $(GROUP_DIR)/run.h5 $(BIN)
	$(BIN) render $< --strip $@

# One command writes both: the poster is the movie's first frame.
$(GROUP_DIR)/movie.mp4 $(GROUP_DIR)/poster.png &: $(GROUP_DIR)/run.h5 $(BIN)
	$(BIN) render $< --movie $(GROUP_DIR)/movie.mp4 --poster $(GROUP_DIR)/poster.png

PIPELINE += $(GROUP_DIR)/strip.png $(GROUP_DIR)/movie.mp4 $(GROUP_DIR)/poster.png
