// Included by syntax_error.comp; line 4 below is the deliberate error.
RT_FN float rt_fine(float a) { return a * 2.0f; }

RT_FN float rt_broken(float a) { return a * ; }
