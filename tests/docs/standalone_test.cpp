// The repository explains itself: no comment or document points to the paper's restatement kept
// outside the repository or names a tracker entry instead of giving its reason, and every section
// of docs/paper-notes.md that a file cites exists. The patterns are assembled from pieces so that
// this file does not match them itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kRoot = ANPC_SOURCE_DIR;

// The folders and top-level files a reader of the repository reads.
constexpr std::array kFolders = {"include",  "src",     "apps",    "python", "tests", "bench",
                                 "examples", "scripts", "configs", "docs",   "cmake", ".ci"};
constexpr std::array kTopFiles = {"README.md", "CMakeLists.txt", "Makefile"};

struct TextFile {
  std::string path;  // relative to the repository
  std::vector<std::string> lines;
};

bool is_text(const std::string& content) { return content.find('\0') == std::string::npos; }

std::vector<TextFile> repository_text_files() {
  std::vector<fs::path> paths;
  for (const char* folder : kFolders) {
    const fs::path dir = kRoot / folder;
    if (!fs::is_directory(dir)) continue;
    for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
         ++it) {
      if (it->is_directory() && it->path().filename() == "node_modules") {
        it.disable_recursion_pending();
        continue;
      }
      const auto ext = it->path().extension();
      // Figures and the npm lock file are not prose.
      if (it->is_regular_file() && ext != ".png" && ext != ".svg" && ext != ".json") {
        paths.push_back(it->path());
      }
    }
  }
  for (const char* file : kTopFiles) {
    if (fs::is_regular_file(kRoot / file)) paths.push_back(kRoot / file);
  }
  std::sort(paths.begin(), paths.end());

  std::vector<TextFile> files;
  for (const auto& path : paths) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string content = buffer.str();
    if (!is_text(content)) continue;
    TextFile file{fs::relative(path, kRoot).generic_string(), {}};
    std::istringstream lines(content);
    for (std::string line; std::getline(lines, line);) file.lines.push_back(line);
    files.push_back(std::move(file));
  }
  return files;
}

const std::vector<TextFile>& files() {
  static const std::vector<TextFile> all = repository_text_files();
  return all;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// "file:line: text" for every line that contains `word` (in any case) and matches `pattern`
// (the word first: std::regex is slow).
std::vector<std::string> lines_matching(const std::string& word, const std::regex& pattern) {
  std::vector<std::string> hits;
  for (const auto& file : files()) {
    for (std::size_t i = 0; i < file.lines.size(); ++i) {
      if (lower(file.lines[i]).find(word) != std::string::npos &&
          std::regex_search(file.lines[i], pattern)) {
        hits.push_back(file.path + ":" + std::to_string(i + 1) + ": " + file.lines[i]);
      }
    }
  }
  return hits;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& line : lines) out += "  " + line + "\n";
  return out;
}

const std::string kNotes = std::string("paper-") + "notes.md";

TEST(Standalone, FindsTheRepositoryFiles) {
  // A wrong root would make the other checks pass on nothing.
  const auto& all = files();
  EXPECT_GT(all.size(), 100U);
  const auto has = [&](const std::string& path) {
    return std::any_of(all.begin(), all.end(), [&](const TextFile& f) { return f.path == path; });
  };
  EXPECT_TRUE(has("README.md"));
  EXPECT_TRUE(has("docs/" + kNotes));
  EXPECT_TRUE(has("include/anpc/core/types.hpp"));
}

TEST(Standalone, NoFileCitesTheRestatementOutsideTheRepository) {
  const std::string name = std::string("READ") + "ING";
  const auto hits = lines_matching(lower(name), std::regex(name + "\\.md"));
  EXPECT_TRUE(hits.empty()) << "cite the paper's equation or docs/" << kNotes << " instead, in:\n"
                            << joined(hits);
}

TEST(Standalone, NoFileNamesATrackerEntry) {
  const std::string word = std::string("iss") + "ue";
  const std::regex pattern("\\b" + word + " ?#?[0-9]|\\bthe " + word + "\\b|\\b" + word +
                               "'s\\b|\\bthe [a-z-]+ " + word + "\\b",
                           std::regex::icase);
  const auto hits = lines_matching(word, pattern);
  EXPECT_TRUE(hits.empty()) << "say the reason itself instead of naming the entry, in:\n"
                            << joined(hits);
}

TEST(Standalone, EveryCitedSectionOfThePaperNotesExists) {
  std::set<int> headings;
  const std::regex heading("^## ([0-9]+) ");
  const auto notes = std::find_if(files().begin(), files().end(),
                                  [](const TextFile& f) { return f.path == "docs/" + kNotes; });
  ASSERT_NE(notes, files().end());
  for (const auto& line : notes->lines) {
    std::smatch m;
    if (std::regex_search(line, m, heading)) headings.insert(std::stoi(m[1]));
  }
  ASSERT_FALSE(headings.empty());

  // "NOTES sec. 2", "NOTES sec. 2 and sec. 8", "NOTES sec. 2, sec. 8".
  const std::regex citation(kNotes.substr(0, kNotes.size() - 3) +
                            "\\.md((?:(?:,| and)? sec\\. [0-9]+)+)");
  const std::regex section("sec\\. ([0-9]+)");
  std::vector<std::string> missing;
  int citations = 0;
  for (const auto& file : files()) {
    for (std::size_t i = 0; i < file.lines.size(); ++i) {
      const std::string& line = file.lines[i];
      for (auto it = std::sregex_iterator(line.begin(), line.end(), citation);
           it != std::sregex_iterator(); ++it) {
        const std::string sections = (*it)[1];
        for (auto s = std::sregex_iterator(sections.begin(), sections.end(), section);
             s != std::sregex_iterator(); ++s) {
          ++citations;
          if (headings.count(std::stoi((*s)[1])) == 0) {
            missing.push_back(file.path + ":" + std::to_string(i + 1) + ": sec. " + (*s)[1].str());
          }
        }
      }
    }
  }
  EXPECT_GT(citations, 0);
  EXPECT_TRUE(missing.empty()) << "cited sections without a heading in docs/" << kNotes << ":\n"
                               << joined(missing);
}

}  // namespace
