/* Sanitizer builds only: libraries that GL drivers dlopen stay loaded, so
 * LeakSanitizer can name the library behind a driver's own leak (and the
 * suppressions in tests/lsan.supp can match it) instead of reporting an
 * unknown module. */
int dlclose(void *handle);
int dlclose(void *handle)
{
    (void)handle;
    return 0;
}
