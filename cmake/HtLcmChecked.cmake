# Checked LCM decoding, made in the build tree from the installed LCM (nothing
# of LCM is committed). lcm-gen 1.3.1's C decoders trust the lengths and
# counts they read: a negative string length is malloc'd and memcpy'd (one
# datagram from any host crashed the filter and the logger), a huge array
# count is malloc'd, and a decode that fails half-way leaks what it already
# allocated. Two steps make every generated decoder safe for any bytes:
#
# 1. ht_lcm_checked_coretypes(IN OUT) at configure time: a copy of
#    lcm_coretypes.h whose primitive decoders refuse a negative count, a
#    negative maxlen and a size beyond maxlen (computed in 64 bits), and whose
#    string decoder refuses a length < 1, a length beyond the buffer and a
#    string without its terminating NUL, leaving every pointer it did not fill
#    NULL. It goes first on the include path of the generated types.
# 2. cmake -P HtLcmChecked.cmake -DHT_GEN_C=file.c after lcm-gen: each
#    variable-length array's count is checked against the bytes left before
#    its malloc, and <type>_decode() clears *p first and, on failure, frees
#    what was decoded and clears *p again (no leak, nothing dangling).
# Each edit must match the installed text exactly once, or the build stops:
# a new LCM version is reviewed, not silently left unchecked.

function(_ht_replace_once var from to what)
  string(FIND "${${var}}" "${from}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "HtLcmChecked: ${what}: the expected lcm-gen 1.3.1 text was not found; "
                        "review cmake/HtLcmChecked.cmake for this LCM version")
  endif()
  string(LENGTH "${from}" n)
  math(EXPR after "${at} + ${n}")
  string(SUBSTRING "${${var}}" ${after} -1 rest)
  string(FIND "${rest}" "${from}" again)
  if(NOT again EQUAL -1)
    message(FATAL_ERROR "HtLcmChecked: ${what}: the text occurs more than once")
  endif()
  string(REPLACE "${from}" "${to}" out "${${var}}")
  set(${var} "${out}" PARENT_SCOPE)
endfunction()

function(ht_lcm_checked_coretypes in out)
  file(READ "${in}" h)
  foreach(t byte int8_t int16_t int32_t int64_t)
    if(t STREQUAL "byte")
      set(ct uint8_t)
    else()
      set(ct ${t})
    endif()
    _ht_replace_once(h
      "static inline int __${t}_decode_array(const void *_buf, int offset, int maxlen, ${ct} *p, int elements)\n{\n"
      "static inline int __${t}_decode_array(const void *_buf, int offset, int maxlen, ${ct} *p, int elements)\n{\n    /* handtrack: checked (cmake/HtLcmChecked.cmake) */\n    if (elements < 0 || maxlen < 0 || offset < 0 || (int64_t) sizeof(${ct}) * elements > maxlen || (elements > 0 && (p == NULL || _buf == NULL)))\n        return -1;\n    if (elements == 0) /* an empty array: nothing to read (and p may be NULL: no memcpy(NULL, ., 0)) */\n        return 0;\n"
      "__${t}_decode_array")
  endforeach()
  # the arrays copied with memcpy: an empty one may have p == NULL (a decoded empty array), and
  # memcpy(., NULL, 0) is undefined behaviour (UBSan says so for an HT_SESSION with no sensors)
  foreach(t byte int8_t)
    if(t STREQUAL "byte")
      set(ct uint8_t)
    else()
      set(ct ${t})
    endif()
    _ht_replace_once(h
      "static inline int __${t}_encode_array(void *_buf, int offset, int maxlen, const ${ct} *p, int elements)\n{\n"
      "static inline int __${t}_encode_array(void *_buf, int offset, int maxlen, const ${ct} *p, int elements)\n{\n    if (elements == 0) /* handtrack: empty, p may be NULL */\n        return 0;\n"
      "__${t}_encode_array")
    _ht_replace_once(h
      "static inline int __${t}_clone_array(const ${ct} *p, ${ct} *q, int elements)\n{\n"
      "static inline int __${t}_clone_array(const ${ct} *p, ${ct} *q, int elements)\n{\n    if (elements == 0) /* handtrack: empty, p and q may be NULL */\n        return 0;\n"
      "__${t}_clone_array")
  endforeach()
  _ht_replace_once(h
    "static inline int __string_decode_array_cleanup(char **s, int elements)\n{\n"
    "static inline int __string_decode_array_cleanup(char **s, int elements)\n{\n    if (s == NULL) /* handtrack: an array whose allocation was refused */\n        return 0;\n"
    "__string_decode_array_cleanup")
  set(orig_string_decode [=[static inline int __string_decode_array(const void *_buf, int offset, int maxlen, char **p, int elements)
{
    int pos = 0, thislen;
    int element;

    for (element = 0; element < elements; element++) {
        int32_t length;

        // read length including \0
        thislen = __int32_t_decode_array(_buf, offset + pos, maxlen - pos, &length, 1);
        if (thislen < 0) return thislen; else pos += thislen;

        p[element] = (char*) malloc(length);
        thislen = __int8_t_decode_array(_buf, offset + pos, maxlen - pos, (int8_t*) p[element], length);
        if (thislen < 0) return thislen; else pos += thislen;
    }

    return pos;
}]=])
  set(checked_string_decode [=[static inline int __string_decode_array(const void *_buf, int offset, int maxlen, char **p, int elements)
{
    /* handtrack: checked (cmake/HtLcmChecked.cmake). A length < 1 (it counts
     * the NUL), beyond the buffer, or a string without its NUL is refused;
     * every pointer not filled is NULL, so *_decode_cleanup is safe after a
     * failure. */
    int pos = 0, thislen;
    int element;

    if (elements < 0 || (elements > 0 && p == NULL))
        return -1;
    for (element = 0; element < elements; element++)
        p[element] = NULL;
    for (element = 0; element < elements; element++) {
        int32_t length;

        // read length including \0
        thislen = __int32_t_decode_array(_buf, offset + pos, maxlen - pos, &length, 1);
        if (thislen < 0) return thislen; else pos += thislen;

        if (length < 1 || length > maxlen - pos)
            return -1;
        if (((const char*) _buf)[offset + pos + length - 1] != '\0')
            return -1;
        p[element] = (char*) malloc(length);
        if (p[element] == NULL)
            return -1;
        thislen = __int8_t_decode_array(_buf, offset + pos, maxlen - pos, (int8_t*) p[element], length);
        if (thislen < 0) return thislen; else pos += thislen;
    }

    return pos;
}]=])
  _ht_replace_once(h "${orig_string_decode}" "${checked_string_decode}" "__string_decode_array")
  string(PREPEND h "/* Generated by handtrack's cmake/HtLcmChecked.cmake from ${in}: do not edit, do not commit. */\n")
  file(WRITE "${out}.tmp" "${h}")
  file(COPY_FILE "${out}.tmp" "${out}" ONLY_IF_DIFFERENT)
  file(REMOVE "${out}.tmp")
endfunction()

# Step 2, as a script: cmake -DHT_GEN_C=ht_foo_t.c -DHT_TYPE=ht_foo_t -P HtLcmChecked.cmake
if(CMAKE_SCRIPT_MODE_FILE AND DEFINED HT_GEN_C)
  file(READ "${HT_GEN_C}" c)
  set(T ${HT_TYPE})
  # variable-length arrays: count checked against the bytes left, before the malloc
  string(REGEX MATCHALL "p\\[element\\]\\.[A-Za-z0-9_]+ = \\([^)]*\\) lcm_malloc\\(sizeof\\([^)]*\\) \\* p\\[element\\]\\.[A-Za-z0-9_]+\\)" allocs "${c}")
  foreach(a IN LISTS allocs)
    string(REGEX REPLACE ".*\\* p\\[element\\]\\.([A-Za-z0-9_]+)\\)" "\\1" n "${a}")
    _ht_replace_once(c "        ${a};\n"
      "        if (p[element].${n} < 0 || p[element].${n} > maxlen - pos) /* handtrack: checked count */\n            return -1;\n        ${a};\n"
      "${T} array ${n}")
  endforeach()
  string(REGEX MATCHALL "lcm_malloc\\([^;]*\\* p\\[element\\]" all_decode_allocs "${c}")
  list(LENGTH allocs n_checked)
  list(LENGTH all_decode_allocs n_all)
  if(NOT n_checked EQUAL n_all)
    message(FATAL_ERROR "HtLcmChecked: ${T}: ${n_all} array allocations in the decoder, ${n_checked} recognised")
  endif()
  if(c MATCHES "__ht_[a-z0-9_]+_decode_array\\(buf, offset \\+ pos, maxlen - pos, &?\\(?p\\[element\\]")
    message(FATAL_ERROR "HtLcmChecked: ${T} nests another type: its partial-failure clean-up is not reviewed")
  endif()
  _ht_replace_once(c
    "int ${T}_decode(const void *buf, int offset, int maxlen, ${T} *p)\n{\n"
    "static int ${T}_decode_unchecked_(const void *buf, int offset, int maxlen, ${T} *p)\n{\n"
    "${T}_decode")
  string(APPEND c "
/* handtrack (cmake/HtLcmChecked.cmake): *p is cleared first; a failed decode
 * frees what it had allocated and leaves *p cleared, so callers neither leak
 * nor see a half-decoded message. */
int ${T}_decode(const void *buf, int offset, int maxlen, ${T} *p)
{
    memset(p, 0, sizeof(*p));
    if (buf == NULL || offset < 0 || maxlen < 0)
        return -1;
    int r = ${T}_decode_unchecked_(buf, offset, maxlen, p);
    if (r < 0) {
        __${T}_decode_array_cleanup(p, 1);
        memset(p, 0, sizeof(*p));
    }
    return r;
}
")
  file(WRITE "${HT_GEN_C}" "${c}")
endif()
